// Electrodes: faces of the box held at potentials that may change in time
// (constant, sine, ramp), and the external field they and the uniform field
// make. The field is linear in the potentials: it is solved once per unit
// potential and scaled (model.md section 3). Solved here for the geometry of
// parallel plates: two opposite conducting faces, the side faces insulating,
// periodic or open, where the field between them is uniform, (V_lo - V_hi)/d.
#pragma once
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

class ExternalField {
 public:
  ExternalField() = default;
  // Throws Error (naming field.electrode) for electrode layouts it cannot solve.
  explicit ExternalField(const Scenario &sc);

  // The field (V/m) at point x and time t; uniform in the layouts handled here.
  Vec3 at(const Vec3 &x, double t) const;
  bool constant() const { return constant_; }

 private:
  Vec3 uniform_;
  struct Plate {
    int axis = 2;
    double gap = 1;  // distance between the two faces (m)
    PotentialSpec low, high;  // potentials of the face at the low and high end of the axis
  };
  std::vector<Plate> plates_;
  bool constant_ = true;
};

double potential_at(const PotentialSpec &p, double t);

}  // namespace tribo
