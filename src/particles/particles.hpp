// Particle data, one array per property (structure of arrays). The field table
// `for_each_field` lists every per-particle array once, so growing, reordering,
// checkpointing and migration walk the same list: adding a field is one line.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace tribo {

// A solid sphere's mass (kg): the one expression, so that a grain fed later weighs the same bits.
inline double sphere_mass(double density, double r) { return density * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r; }

struct Particles {
  // state
  std::vector<std::int64_t> id;     // the order of storage and of every sum (particles/numbering.hpp)
  std::vector<std::int64_t> label;  // the id the outputs show: a bed file's own, else the same as id
  std::vector<int> species;
  std::vector<int> material;
  std::vector<Vec3> x, v, w;   // position (m), velocity (m/s), angular velocity (rad/s)
  std::vector<double> radius;  // m
  std::vector<double> mass;    // kg
  std::vector<double> charge;  // C
  std::vector<double> work_function;  // V (Phi / e), the material's plus this grain's spread
  std::vector<double> charge_sent_to_ground;  // C, by charge relaxation, cumulative
  std::vector<Vec3> x_listed;  // position at the last neighbour-list build (m), wrapped into periodic directions
  std::vector<Vec3> x_field;   // position at the last whole refresh of the granules' field (m)
  std::vector<double> charge_field;  // charge then (C): FieldRefresh measures from both
  // per step, not state
  std::vector<Vec3> f, t;      // force (N), torque (N m)
  std::vector<Vec3> efield;    // field of the other charges and the images at the centre (V/m)
  std::vector<Vec3> efield_far;  // its smooth (far) part at the last whole refresh, for a solver that splits (V/m)
  std::vector<Sym3> efield_grad;  // the gradient of efield, for a solver that gives it (V/m^2)

  std::size_t size() const { return id.size(); }
  // A solid sphere's moment of inertia (kg m^2), worked out where it is used rather than stored:
  // 8 B a particle less for every step to bring in from memory.
  static double sphere_inertia(double m, double r) { return 0.4 * m * r * r; }
  double inertia(std::size_t i) const { return sphere_inertia(mass[i], radius[i]); }
  bool empty() const { return id.empty(); }

  // Calls fn(array) for every per-particle array.
  template <typename Fn>
  void for_each_field(Fn &&fn) { fields(*this, fn); }
  template <typename Fn>
  void for_each_field(Fn &&fn) const { fields(*this, fn); }

  void resize(std::size_t n) {
    for_each_field([n](auto &a) { a.resize(n); });
  }
  // Appends one particle at rest in rotation; mass and inertia from its density.
  // (Out of line: GCC 12 warns falsely on the inlined growth of an empty set.)
  void add(std::int64_t pid, int sp, int mat, Vec3 pos, Vec3 vel, double r, double density, double q);

 private:
  // The one list of per-particle arrays: growth, checkpoints and outputs walk it.
  template <typename Self, typename Fn>
  static void fields(Self &s, Fn &fn) {
    fn(s.id); fn(s.label); fn(s.species); fn(s.material); fn(s.x); fn(s.v); fn(s.w);
    fn(s.radius); fn(s.mass); fn(s.charge); fn(s.work_function); fn(s.charge_sent_to_ground);
    fn(s.x_listed); fn(s.x_field); fn(s.charge_field);
    fn(s.f); fn(s.t); fn(s.efield); fn(s.efield_far); fn(s.efield_grad);
  }
};

}  // namespace tribo
