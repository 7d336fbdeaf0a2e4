// What the outputs read from a Simulation's gathered state: the observables of a
// series row, the walls' charges and the check that charge is conserved.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "run/simulation.hpp"

namespace tribo {

std::vector<Vec3> Simulation::wall_points() const {
  std::vector<Vec3> pts;
  for (const auto &s : wall_states_) pts.push_back(s.point);
  return pts;
}

namespace {
double wall_charge_of(const RunState &st, std::size_t nw, std::size_t w) {
  double sum = 0;
  for (std::size_t i = 0; i < st.particles.size(); ++i) sum += st.wall_slots[i * nw + w].charge;
  return sum;
}
}  // namespace

std::vector<double> Simulation::wall_charges(const RunState &st) const {
  std::vector<double> out;
  // with the parts of grains that left since
  for (std::size_t w = 0; w < walls_.size(); ++w)
    out.push_back(wall_charge_of(st, walls_.size(), w) + (flow_.on ? flow_.departed_wall_charge[w] : 0.0) + 0.0);
  return out;
}

double Simulation::total_charge(const RunState &st) const {
  const Particles &p = st.particles;
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.charge[i] + p.charge_sent_to_ground[i];
  for (std::size_t w = 0; w < walls_.size(); ++w) sum += wall_charge_of(st, walls_.size(), w);
  if (flow_.on) {  // what grains carried out, and their parts of the walls' accounts
    sum += flow_.departed_charge;
    for (double q : flow_.departed_wall_charge) sum += q;
  }
  return sum;
}

void Simulation::check_charge_conservation(const RunState &st) const {
  std::optional<Error> problem;
  if (comm_.root()) {
    const Particles &p = st.particles;
    double scale = 0;
    for (std::size_t i = 0; i < p.size(); ++i) scale += std::fabs(p.charge[i]) + std::fabs(p.charge_sent_to_ground[i]);
    for (std::size_t w = 0; w < walls_.size(); ++w) scale += std::fabs(wall_charge_of(st, walls_.size(), w));
    for (const Departure &d : flow_.departures) scale += std::fabs(d.charge) + std::fabs(d.charge_to_ground);
    for (const Tally &t : flow_.fed) scale += std::fabs(t.charge);
    const double total = total_charge(st);
    const double drift = total - initial_charge_;
    if (std::fabs(drift) > 1e-12 * scale + 1e-30)
      problem = Error(fmt::format("charge is not conserved at t = {:.6g} s: particles, walls and ground hold {:.6g} C, "
                                  "{:.3g} C more than at the start (scale {:.3g} C). This is a bug: please report it "
                                  "with the scenario",
                                  time_, total, drift, scale));
  }
  comm_.agree(problem ? &*problem : nullptr);
}

Observables Simulation::observe(const RunState &st) const {
  const Particles &p = st.particles;
  const std::size_t nw = walls_.size();
  Observables o;
  o.time = time_;
  double mass = 0, mz = 0;
  o.top_height = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    o.ke_translational += 0.5 * p.mass[i] * norm2(p.v[i]);
    o.ke_rotational += 0.5 * p.inertia(i) * norm2(p.w[i]);
    mass += p.mass[i];
    mz += p.mass[i] * p.x[i].z;
    o.top_height = std::max(o.top_height, p.x[i].z + p.radius[i]);
  }
  o.com_height = mass > 0 ? mz / mass : 0;
  if (p.size() == 0) o.top_height = 0;
  o.contacts_particle = st.contacts_particle;
  for (const WallSlot &s : st.wall_slots) o.contacts_wall += s.h.area > 0;
  o.container_offset = motion_.offset(time_);
  for (std::size_t w = 0; w < nw; ++w) {
    Vec3 force;  // on the wall, summed in id order
    for (std::size_t i = 0; i < p.size(); ++i) force -= st.wall_slots[i * nw + w].force;
    o.wall_normal_force.push_back(0.0 - dot(force, walls_[w].normal) + 0.0);
    o.wall_charge.push_back(wall_charge_of(st, nw, w) + 0.0);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    o.particle_charge += p.charge[i];
    o.charge_to_ground += p.charge_sent_to_ground[i];
    // the surface field of a grain from its own charge, plus the uniform field
    const Vec3 around = external_.at(p.x[i], time_) + (solver_ ? p.efield[i] : Vec3{});
    o.max_surface_field = std::max(o.max_surface_field,
                                   std::fabs(p.charge[i]) * kCoulomb / (p.radius[i] * p.radius[i]) + norm(around));
  }
  o.field_energy = field_energy_;
  return o;
}

}  // namespace tribo
