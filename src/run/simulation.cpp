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

void Simulation::compute_forces(bool kick, bool drift_next) {
  // the field of the charges as they are before this step's exchange
  // (the far part every field.update_interval steps; the near part alone in between, when asked)
  const bool whole = steps_ % sc_.field_update_interval == 0;
  const bool near = !whole && sc_.short_range_interval > 0 && steps_ % sc_.short_range_interval == 0;
  if (solver_ && (whole || near)) {
    const auto t0 = std::chrono::steady_clock::now();
    update_field(near);
    times_.field += seconds_since(t0);
  }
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
  // the body forces (gravity along -z, q E on each charge) and, in a step, the second
  // half kick, on each block of particles as soon as its contact forces are final
  const double g = sc_.gravity, dt = dt_;
  const bool with_field = solver_ != nullptr;
  // no field anywhere: q E is zero, and the charges need not be read (on a large bed, 8 B a particle)
  const bool field_on_charges = with_field || local || norm2(e) != 0;
  // the runaway test of each charge, once it is final, while it is in the cache (with relaxation
  // the charges change after this: charge_problem() looks at them itself)
  const bool check_charges = kick && sc_.charging.enabled && !relaxing_;
  runaway_.store(kNoRunaway, std::memory_order_relaxed);
  const ContactForces::BlockDone finish = [&](std::int64_t b, std::int64_t end, Vec3 *f, Vec3 *t) {
    const double *mass = p_.mass.data(), *charge = p_.charge.data();
    if (check_charges)
      for (std::int64_t ii = b; ii < end; ++ii)
        if (runaway(static_cast<std::size_t>(ii))) {
          // the lowest such particle of all blocks, whichever thread finds it
          std::int64_t seen = runaway_.load(std::memory_order_relaxed);
          while (ii < seen && !runaway_.compare_exchange_weak(seen, ii, std::memory_order_relaxed)) {
          }
          break;
        }
    for (std::int64_t ii = b; ii < end; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      Vec3 fi = f[ii - b];
      fi.z -= mass[i] * g;
      if (field_on_charges) {
        const Vec3 ext = local ? external_at_[i] : e;
        fi += charge[i] * (with_field ? ext + p_.efield[i] : ext);
      }
      f[ii - b] = fi;
    }
    // the state keeps the forces unless the next step's first half kick spends them now
    if (!(kick && drift_next) && f != p_.f.data() + b)
      for (std::int64_t ii = b; ii < end; ++ii) {
        p_.f[static_cast<std::size_t>(ii)] = f[ii - b];
        p_.t[static_cast<std::size_t>(ii)] = t[ii - b];
      }
    if (!kick) return;
    kick_block(p_, b, end, dt, true, drift_next, f, t);
    if (!drift_next) return;
    // the next step's rebuild test
    bool moved = false;
    for (std::int64_t ii = b; ii < end && !moved; ++ii)
      moved = list_.moved_too_far(static_cast<std::size_t>(ii), p_.x[static_cast<std::size_t>(ii)]);
    if (moved) moved_far_.store(true, std::memory_order_relaxed);
  };
  moved_far_.store(false, std::memory_order_relaxed);
  const ContactStats stats = contacts_.compute(p_, list_, domain_, walls_, wall_states_, dt_, &finish);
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
    bool outside = !(x.z >= lost_below_ && x.z <= lost_above_);
    for (int k = 0; k < 2; ++k)  // sideways, where no period brings it back
      outside = outside || (!domain_.periodic[k] && !(x[k] >= lost_lo_[k] && x[k] <= lost_hi_[k]));
    if (outside)
      return Error(fmt::format("particle {} left the container at t = {:.6g} s (step {}): now at ({:.4g}, {:.4g}, {:.4g}) m. "
                               "If it was thrown out, close the top or lower the vibration; else halve simulation.dt",
                               p_.label[i], time_, steps_, x.x, x.y, x.z),
                   sc_.place_of("simulation.dt"), "simulation.dt");
  }
  return std::nullopt;
}

void Simulation::step(bool next_follows) {
  bool moved;
  if (ahead_) {  // the last step did the drift
    moved = moved_far_.load(std::memory_order_relaxed) || !list_.fits(p_);
    ahead_ = false;
  } else {
    kick_drift(p_, n_owned_, dt_);
    moved = list_.needs_rebuild(p_, n_owned_);
  }
  time_ += dt_;
  update_walls();
  auto t0 = std::chrono::steady_clock::now();
  const bool rebuild = comm_.any(moved);
  times_.exchange += seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (rebuild) {
    const auto problem = particle_problem();
    comm_.agree(problem ? &*problem : nullptr);
    // the histories by id, before the particles move between ranks (one process: they stay in the list)
    std::vector<PairContact> contacts;
    if (comm_.parallel()) contacts = list_.contacts(p_, n_owned_);
    for (std::size_t i = 0; i < n_owned_; ++i) {
      domain_.wrap(p_.x[i]);
      p_.x_listed[i] = p_.x[i];
    }
    distribute(comm_.parallel() ? &contacts : nullptr, steps_ - balanced_at_ >= sc_.rebalance_every);
    migrations_ += static_cast<std::int64_t>(exchange_.sent());
    times_.rebuild += seconds_since(t0);
  } else {
    exchange_.update_ghosts(comm_, p_);
    times_.exchange += seconds_since(t0);
  }
  compute_forces(true, next_follows);  // with the second half kick
  if (relaxing_) relax_charges();
  if (sc_.charging.enabled) {
    const auto problem = charge_problem();
    const auto t1 = std::chrono::steady_clock::now();
    comm_.agree(problem ? &*problem : nullptr);
    times_.exchange += seconds_since(t1);
  }
  ++steps_;
  ahead_ = next_follows;
}

bool Simulation::runaway(std::size_t i) const {
  // A grain whose own surface field passes 1 GV/m (300 times air breakdown) has a charge no
  // grain can hold: the exchange ran away.
  return !(std::fabs(p_.charge[i]) * kCoulomb <= kRunawayField * p_.radius[i] * p_.radius[i]);
}

std::optional<Error> Simulation::charge_problem() const {
  std::int64_t bad = -1;
  if (!relaxing_) {  // found as the step's forces were finished
    const std::int64_t first = runaway_.load(std::memory_order_relaxed);
    if (first != kNoRunaway) bad = first;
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
