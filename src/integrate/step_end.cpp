#include "integrate/step_end.hpp"

#include <cmath>

#include "fluid/drag.hpp"
#include "integrate/verlet.hpp"
#include "charging/runaway.hpp"

namespace tribo {

StepEnd::StepEnd(Particles &p, const NeighborList &list, const StepEndSetup &setup)
    : p_(p), list_(list), setup_(setup),
      field_on_charges_(setup.particle_field || setup.external_at || norm2(setup.external_uniform) != 0) {}

void StepEnd::finished(std::int64_t b, std::int64_t e, Vec3 *f, Vec3 *t, bool stored) {
  // (with charge relaxation the charges change after the step's forces: the run checks them itself)
  if (setup_.check_charges) check_charges(b, e);
  body_forces(b, e, f);
  if (setup_.air) air_forces(b, e, f);
  if (setup_.kick && setup_.quench > 0) quench(b, e, f, t);
  // the state keeps the forces unless the next step's first half kick spends them now
  if (!(setup_.kick && setup_.drift_next) && !stored)
    for (std::int64_t ii = b; ii < e; ++ii) {
      p_.f[static_cast<std::size_t>(ii)] = f[ii - b];
      p_.t[static_cast<std::size_t>(ii)] = t[ii - b];
    }
  if (!setup_.kick) return;
  kick_block(p_, b, e, setup_.dt, true, setup_.drift_next, f, t);
  if (!setup_.drift_next) return;
  bool moved = false;
  for (std::int64_t ii = b; ii < e && !moved; ++ii)
    moved = list_.moved_too_far(static_cast<std::size_t>(ii), p_.x[static_cast<std::size_t>(ii)]);
  if (moved) moved_far_.store(true, std::memory_order_relaxed);
}

void StepEnd::body_forces(std::int64_t b, std::int64_t e, Vec3 *f) const {
  const double *mass = p_.mass.data(), *charge = p_.charge.data();
  const double g = setup_.gravity;
  const Vec3 *local = setup_.external_at ? setup_.external_at->data() : nullptr;
  const Vec3 uniform = setup_.external_uniform;
  for (std::int64_t ii = b; ii < e; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    Vec3 fi = f[ii - b];
    fi.z -= mass[i] * g;
    if (field_on_charges_) {
      const Vec3 ext = local ? local[i] : uniform;
      fi += charge[i] * (setup_.particle_field ? ext + p_.efield[i] : ext);
    }
    f[ii - b] = fi;
  }
}

void StepEnd::quench(std::int64_t b, std::int64_t e, Vec3 *f, Vec3 *t) const {
  const double rate = 1.0 / setup_.quench;
  for (std::int64_t ii = b; ii < e; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    f[ii - b] -= (p_.mass[i] * rate) * p_.v[i];
    t[ii - b] -= (p_.inertia(i) * rate) * p_.w[i];
  }
}

void StepEnd::air_forces(std::int64_t b, std::int64_t e, Vec3 *f) const {
  const AirSpec &air = *setup_.air;
  for (std::int64_t ii = b; ii < e; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    Vec3 fi = drag_force(air.density, air.viscosity, air.velocity, p_.radius[i], p_.v[i]);
    if (air.buoyancy) fi.z += buoyancy_force(air.density, p_.radius[i], setup_.gravity);
    f[ii - b] += fi;
  }
}

void StepEnd::check_charges(std::int64_t b, std::int64_t e) {
  for (std::int64_t ii = b; ii < e; ++ii)
    if (runaway_charge(p_.charge[static_cast<std::size_t>(ii)], p_.radius[static_cast<std::size_t>(ii)])) {
      // the lowest such particle of all runs, whichever thread finds it
      std::int64_t seen = runaway_.load(std::memory_order_relaxed);
      while (ii < seen && !runaway_.compare_exchange_weak(seen, ii, std::memory_order_relaxed)) {
      }
      return;
    }
}

}  // namespace tribo
