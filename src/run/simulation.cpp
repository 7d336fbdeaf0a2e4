#include "run/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <new>
#include <numbers>

#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "core/constants.hpp"
#include "core/parallel.hpp"
#include "integrate/step_end.hpp"
#include "integrate/verlet.hpp"
#include "field/conductors.hpp"
#include "field/image_order.hpp"
#include "field/mesh_solver.hpp"
#include "io/particles_csv.hpp"
#include "particles/initial_state.hpp"
#include "particles/numbering.hpp"
#include "particles/placement.hpp"
#include "run/simulation_parts.hpp"

namespace tribo {

void Simulation::update_walls() {
  const Vec3 offset = motion_.offset(container_moving_ ? time_ : 0.0);
  const Vec3 vel = container_moving_ ? motion_.velocity(time_) : Vec3{};
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    wall_states_[w].point = walls_[w].point + (walls_[w].moves ? offset : Vec3{});
    wall_states_[w].velocity = walls_[w].moves ? vel : Vec3{};
  }
}

Vec3 Simulation::container_offset() const { return container_moving_ ? motion_.offset(time_) : Vec3{}; }

void Simulation::update_field_if_due(bool first) {
  // the field of the charges as they are before this step's exchange: the whole of it when
  // FieldRefresh says (every field.update_interval steps, or once the particles moved or the
  // charges changed too far), the near part alone in between every short_range_interval steps
  if (!solver_) return;
  const auto t0 = std::chrono::steady_clock::now();
  const bool whole = first || refresh_.due(steps_, p_, n_owned_, domain_, container_offset(), comm_);
  const bool near = !whole && sc_.short_range_interval > 0 && steps_ % sc_.short_range_interval == 0;
  if (whole || near) update_field(near);
  if (whole) ++field_refreshes_;
  if (whole && !refresh_.fixed()) refresh_.mark(p_, container_offset());
  times_.field += seconds_since(t0);
}

void Simulation::compute_forces(bool kick, bool drift_next) {
  update_field_if_due(true);
  contact_pass(kick, drift_next);
}

void Simulation::contact_pass(bool kick, bool drift_next) {
  // the electrodes' and the uniform field: one vector when it is the same everywhere, else at each centre
  const Vec3 e = external_.at({}, time_);
  const bool local = !external_.uniform();
  if (local) {
    external_at_.resize(p_.size());  // ghosts too: a contact takes the mean of its two centres'
    for_each_index(static_cast<std::int64_t>(p_.size()), [&](std::int64_t i) {
      external_at_[static_cast<std::size_t>(i)] = external_.at(p_.x[static_cast<std::size_t>(i)], time_);
    });
  }
  contacts_.set_external_field(e, local ? &external_at_ : nullptr);
  StepEndSetup end;
  end.gravity = sc_.gravity;
  end.dt = dt_;
  end.kick = kick;
  end.quench = quench_;
  end.drift_next = kick && drift_next;
  // the runaway test of each charge, once it is final (with relaxation the charges change after
  // this: charge_problem() looks at them itself)
  end.check_charges = kick && sc_.charging.enabled && !relaxing_;
  end.external_uniform = e;
  end.external_at = local ? &external_at_ : nullptr;
  end.particle_field = solver_ != nullptr;
  end.air = sc_.air.drag ? &sc_.air : nullptr;
  StepEnd step_end(p_, list_, end);
  const ContactStats stats = contacts_.compute(p_, list_, domain_, walls_, wall_states_, dt_, &step_end);
  moved_far_ = step_end.moved_far();
  runaway_ = step_end.first_runaway();
  const auto problem = contact_problem(stats);
  comm_.agree(problem ? &*problem : nullptr);
}

std::optional<Error> Simulation::contact_problem(const ContactStats &stats) const {
  if (stats.max_overlap_ratio > sc_.max_overlap) {
    const auto i = static_cast<std::size_t>(stats.worst_particle);
    return Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} at ({:.4g}, {:.4g}, {:.4g}) m overlaps by "
                             "{:.1f} % of its radius (limit simulation.max_overlap = {:.1f} %). The step dt = {:.3g} s "
                             "is too large for the impact speeds here, or the modulus too soft: halve simulation.dt",
                             time_, steps_, p_.label[i], p_.x[i].x, p_.x[i].y, p_.x[i].z, 100 * stats.max_overlap_ratio,
                             100 * sc_.max_overlap, dt_),
                 sc_.place_of("simulation.dt"), "simulation.dt");
  }
  if (stats.through_wall_particle >= 0) {
    const auto i = static_cast<std::size_t>(stats.through_wall_particle);
    return Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} passed through wall '{}' (centre at "
                             "({:.4g}, {:.4g}, {:.4g}) m, behind the wall). Halve simulation.dt",
                             time_, steps_, p_.label[i], walls_[static_cast<std::size_t>(stats.through_wall)].name, p_.x[i].x,
                             p_.x[i].y, p_.x[i].z),
                 sc_.place_of("simulation.dt"), "simulation.dt");
  }
  return std::nullopt;
}

std::optional<Error> Simulation::particle_problem() const {
  for (std::size_t i = 0; i < n_owned_; ++i) {
    const Vec3 &x = p_.x[i], &v = p_.v[i];
    if (!std::isfinite(x.x + x.y + x.z + v.x + v.y + v.z + p_.w[i].x + p_.w[i].y + p_.w[i].z))
      return Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} has a non-finite position or velocity; "
                               "halve simulation.dt",
                               time_, steps_, p_.label[i]),
                   sc_.place_of("simulation.dt"), "simulation.dt");
    // with outlets or feeders a grain out of the container is lost (find_lost), not an error
    if (!flow_.on && outside_container(x))
      return Error(fmt::format("particle {} left the container at t = {:.6g} s (step {}): now at ({:.4g}, {:.4g}, {:.4g}) m. "
                               "If it was thrown out, close the top or lower the vibration; else halve simulation.dt",
                               p_.label[i], time_, steps_, x.x, x.y, x.z),
                   sc_.place_of("simulation.dt"), "simulation.dt");
  }
  return std::nullopt;
}

// Velocity Verlet with the contact pass in its middle. When the caller promised another step at
// once, the last step did this one's first half kick and drift, block by block (StepEnd).
void Simulation::step(bool next_follows) {
  const bool moved = kick_and_drift();  // 1. half kick and drift
  time_ += dt_;
  const bool flow = flow_.on && find_departures();  // grains to leave, or to come in
  update_walls();                       // 2. the walls where they stand now
  refresh_or_rebuild(moved || flow);    // 3. the ghosts, or the neighbour list and the ranks' regions (grains in and out)
  update_field_if_due();                // 4. the field of the charges
  contact_pass(true, next_follows);     // 5. contact forces and charging, body forces, second half kick
  if (relaxing_) relax_charges();       // 6. charge relaxation
  check_charges();                      // 7. a runaway charge stops the run on every rank
  ++steps_;
  particle_steps_ += population_;
  ahead_ = next_follows;
}

bool Simulation::kick_and_drift() {
  if (ahead_) {  // the last step did the drift
    ahead_ = false;
    return moved_far_ || !list_.fits(p_);
  }
  kick_drift(p_, n_owned_, dt_);
  return list_.needs_rebuild(p_, n_owned_);
}

void Simulation::refresh_or_rebuild(bool moved) {
  auto t0 = std::chrono::steady_clock::now();
  const bool rebuild = comm_.any(moved);
  times_.exchange += seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (!rebuild) {
    exchange_.update_ghosts(comm_, p_);
    times_.exchange += seconds_since(t0);
    return;
  }
  const auto problem = particle_problem();
  comm_.agree(problem ? &*problem : nullptr);
  // grains leave or come in (on any rank): the histories then go by id, as between ranks
  if (flow_.on) find_lost();
  const bool population = flow_.on && (comm_.any(!flow_.leaving.empty()) || flow_.feed_due(time_));
  const bool by_id = comm_.parallel() || population;
  // the histories by id, before the particles move between ranks (one process: they stay in the list)
  std::vector<PairContact> contacts;
  if (by_id) contacts = contacts_.pair_contacts().contacts(list_, p_, n_owned_);
  for (std::size_t i = 0; i < n_owned_; ++i) {
    domain_.wrap(p_.x[i]);
    p_.x_listed[i] = p_.x[i];
  }
  std::vector<WallSlot> slots;
  if (population) change_population(slots);
  distribute(by_id ? &contacts : nullptr, steps_ - balanced_at_ >= sc_.rebalance_every, population ? &slots : nullptr);
  migrations_ += static_cast<std::int64_t>(exchange_.sent());
  times_.rebuild += seconds_since(t0);
}

void Simulation::check_charges() {
  if (!sc_.charging.enabled) return;
  const auto problem = charge_problem();
  const auto t1 = std::chrono::steady_clock::now();
  comm_.agree(problem ? &*problem : nullptr);
  times_.exchange += seconds_since(t1);
}

bool Simulation::runaway(std::size_t i) const {
  // A grain whose own surface field passes 1 GV/m (300 times air breakdown) has a charge no
  // grain can hold: the exchange ran away.
  return runaway_charge(p_.charge[i], p_.radius[i]);
}

std::optional<Error> Simulation::charge_problem() const {
  std::int64_t bad = -1;
  if (!relaxing_) {  // found as the step's forces were finished
    if (runaway_ != StepEnd::kNone) bad = runaway_;
  } else {
    for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(n_owned_) && bad < 0; ++ii)
      if (runaway(static_cast<std::size_t>(ii))) bad = ii;
  }
  if (bad < 0) return std::nullopt;
  const auto i = static_cast<std::size_t>(bad);
  return Error(fmt::format("runaway charge at t = {:.6g} s (step {}): particle {} holds {:.3g} C, a surface field of "
                           "{:.3g} V/m, past 1e9 V/m. Lower charging.speedup (now {:g}) or the uniform field, or "
                           "raise charging.cutoff_distance",
                           time_, steps_, p_.label[i], p_.charge[i],
                           std::fabs(p_.charge[i]) * kCoulomb / (p_.radius[i] * p_.radius[i]), sc_.charging.speedup),
               sc_.place_of("charging.speedup"), "charging.speedup");
}

void Simulation::relax_charges() {
  for_each_index(static_cast<std::int64_t>(n_owned_), [&](std::int64_t ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double q = p_.charge[i];
    const double kept = q * relax_factor_[static_cast<std::size_t>(p_.material[i])];
    p_.charge_sent_to_ground[i] += q - kept;
    p_.charge[i] = kept;
  });
}

}  // namespace tribo
