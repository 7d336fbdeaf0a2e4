// Settling before time zero: the container at rest, no charging, until the bed is
// at rest by a kinetic-energy criterion or a maximum time has passed. Its collisions
// are slower than the run's, so it takes a longer step; once the bed has fallen, a
// viscous quench stops the grains that roll on the surface or spin about a contact's
// normal (no contact law resists that spin), which would otherwise keep it from rest.
#include <algorithm>
#include <cmath>

#include "run/simulation.hpp"

namespace tribo {

namespace {
// each grain's share in fixed point, so that the sum (and with it when settling
// ends) is the same on any thread or rank count
constexpr double kRatioUnit = 1e-9;
// a grain flying at the start counts as this many m g d at most (and the sum of
// 1e7 grains' shares stays within 64 bits)
constexpr double kRatioCap = 100;
}  // namespace

void Simulation::settle_energy(SettleReport &r, double rest_energy) const {
  const double g = sc_.gravity != 0 ? std::fabs(sc_.gravity) : 9.81;
  std::int64_t units = 0;
  double energy = 0, mgd = 0;  // (for the report only)
  const auto n = static_cast<std::int64_t>(n_owned_);
#pragma omp parallel for reduction(+ : units, energy, mgd) schedule(static) if (n > 4096)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double ke = 0.5 * p_.mass[i] * norm2(p_.v[i]) + 0.5 * p_.inertia(i) * norm2(p_.w[i]);
    const double ref = p_.mass[i] * g * 2 * p_.radius[i];
    const double ratio = ke / ref;
    units += std::llround((ratio < kRatioCap ? ratio : kRatioCap) / kRatioUnit);  // (NaN: the cap)
    energy += ke;
    mgd += ref;
  }
  const std::vector<double> parts = comm_.all_gather(std::vector<double>{energy, mgd});
  energy = mgd = 0;
  for (std::size_t k = 0; k + 1 < parts.size(); k += 2) {
    energy += parts[k];
    mgd += parts[k + 1];
  }
  const double grains = std::max<double>(1.0, static_cast<double>(comm_.sum(static_cast<std::int64_t>(n_owned_))));
  r.energy_ratio = static_cast<double>(comm_.sum(units)) * kRatioUnit / grains;
  r.energy = energy / grains;
  r.threshold = rest_energy * mgd / grains;
}

SettleReport Simulation::settle(const SettleCriteria &c, const std::function<bool()> &stop,
                                const std::function<void(std::int64_t, std::int64_t)> &each_step) {
  container_moving_ = false;
  contacts_.set_charging(false);
  const double t0 = time_;
  if (c.dt > 0) use_step(c.dt);
  update_walls();
  SettleReport report;
  const auto n = static_cast<std::int64_t>(std::ceil(c.max_time / dt_ - 1e-9));
  const bool watch = c.rest_energy > 0 && c.window > 0;
  const std::int64_t every = watch ? std::max<std::int64_t>(1, std::llround(c.window / 10 / dt_)) : n + 1;
  const auto needed = static_cast<std::int64_t>(std::ceil(c.window / (static_cast<double>(every) * dt_) - 1e-9));
  std::int64_t below = 0, s = 0;  // checks in a row at rest
  while (s < n) {
    ++s;
    const bool check = s % every == 0;
    step(s < n && !check);
    if (each_step) each_step(s, n);
    const bool asked = stop && stop();
    if (comm_.parallel() ? comm_.any(asked) : asked) {
      report.end = SettleReport::End::Interrupted;
      break;
    }
    if (!check) continue;
    settle_energy(report, c.rest_energy);
    if (report.energy_ratio < 100 * c.rest_energy) quench_ = c.quench;  // (the same on every rank)
    below = report.energy_ratio < c.rest_energy ? below + 1 : 0;
    if (below >= needed) {
      report.end = SettleReport::End::AtRest;
      break;
    }
  }
  report.time = static_cast<double>(s) * dt_;
  use_step(timestep_.dt);
  quench_ = 0;
  if (report.end == SettleReport::End::Interrupted) return report;  // (a new run is the way on)
  if (s % every != 0) settle_energy(report, c.rest_energy);
  const auto problem = particle_problem();
  comm_.agree(problem ? &*problem : nullptr);
  time_ = t0;
  steps_ = 0;
  balanced_at_ = 0;
  container_moving_ = true;
  contacts_.set_charging(true);
  contacts_.reset_collisions();  // count from time zero
  update_walls();
  compute_forces(false);
  return report;
}

}  // namespace tribo
