// The field in the box when one face is held at 1 V and the other faces are
// grounded (phi = 0), insulating (no normal field) or periodic: Laplace's
// equation solved by separation of variables (a double Fourier series across
// the face, sinh / cosh along its normal), tabulated once on a grid and
// interpolated. Electrodes scale it by their potential (docs/model.md section 5).
#pragma once
#include <vector>

#include "core/vec3.hpp"

namespace tribo {

enum class FaceCondition { Grounded, Insulating, Periodic };

struct BoxFaces {
  Vec3 origin, size;
  FaceCondition face[3][2] = {};  // [axis][side]: side 0 at origin, 1 at origin + size
};

class UnitFaceField {
 public:
  // Throws std::invalid_argument when the face is periodic.
  UnitFaceField(const BoxFaces &box, int axis, int side, int nodes_longest = 65, int modes = 128);

  // The potential (V) and field (V/m) at x, for 1 V on the face; points outside the box are clamped to it.
  double potential(const Vec3 &x) const;
  Vec3 field(const Vec3 &x) const;
  // Uniform when no mode varies across the face (the sides are insulating or periodic).
  bool uniform() const { return uniform_; }

  // The series itself at x (slow: for building the table, and for tests).
  void evaluate(const Vec3 &x, double &phi, Vec3 &e) const;

 private:
  struct Mode {
    double coefficient, kappa;
  };
  struct Transverse {
    int axis;
    FaceCondition lo, hi;
    double length;
    std::vector<Mode> modes;
    double shape(const Mode &m, double s, double &slope) const;
  };
  void build_table();
  template <typename Fn>
  void interpolate(const Vec3 &x, Fn &&fn) const;

  BoxFaces box_;
  int axis_, side_;
  Transverse across_[2];
  bool uniform_ = false;
  // table: potential and field at nodes origin + (a, b, c) * step
  int n_[3] = {2, 2, 2};
  double step_[3] = {1, 1, 1};
  std::vector<double> phi_;
  std::vector<Vec3> e_;
};

}  // namespace tribo
