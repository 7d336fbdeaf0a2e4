#include "run/timestep.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "laws/registry.hpp"
#include "contact/pair_material.hpp"

namespace tribo {

double rayleigh_time(double radius, double density, double youngs_modulus, double poisson) {
  const double shear = youngs_modulus / (2 * (1 + poisson));
  return std::numbers::pi * radius * std::sqrt(density / shear) / (0.1631 * poisson + 0.8766);
}

TimeStepReport choose_time_step(const Scenario &sc, const ContainerMotion &motion) {
  TimeStepReport rep;
  rep.expected_speed = sc.expected_speed.value_or(
      std::max(2 * motion.peak_speed(), std::sqrt(2 * std::max(sc.gravity, 1e-12) * sc.container.size.z)));
  rep.expected_speed = std::max(rep.expected_speed, 1e-6);
  rep.rayleigh_time = 1e300;
  rep.contact_time = 1e300;
  std::vector<int> wall_materials{sc.container.material};
  for (const auto &w : sc.walls) wall_materials.push_back(w.material);
  const auto law_contact_time = contact_law(sc.contact.model).contact_time;
  ImpactEstimate impact;
  impact.stiffness = sc.contact.stiffness.value_or(0.0);
  impact.speed = rep.expected_speed;
  for (const auto &sp : sc.species) {
    const auto &m = sc.materials[static_cast<std::size_t>(sp.material)];
    const double r = sp.radius.min;
    rep.rayleigh_time = std::min(rep.rayleigh_time, rayleigh_time(r, m.density, m.mechanical_youngs_modulus, m.poisson_ratio));
    const double mass = m.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    for (const auto &other : sc.species) {
      const auto &mo = sc.materials[static_cast<std::size_t>(other.material)];
      const double ro = other.radius.min;
      const double mo_mass = mo.density * 4.0 / 3.0 * std::numbers::pi * ro * ro * ro;
      impact.m_star = mass * mo_mass / (mass + mo_mass);
      impact.r_star = r * ro / (r + ro);
      impact.e_star = effective_modulus(m, mo, false);
      rep.contact_time = std::min(rep.contact_time, law_contact_time(impact));
    }
    for (int wm : wall_materials) {  // a wall: infinite mass and radius
      impact.m_star = mass;
      impact.r_star = r;
      impact.e_star = effective_modulus(m, sc.materials[static_cast<std::size_t>(wm)], false);
      rep.contact_time = std::min(rep.contact_time, law_contact_time(impact));
    }
  }
  if (sc.species.empty()) rep.rayleigh_time = rep.contact_time = 1.0;
  const double by_contact = rep.contact_time / 30.0;
  if (sc.dt) {
    rep.dt = *sc.dt;
  } else {
    rep.dt = std::min(0.2 * rep.rayleigh_time, by_contact);
    rep.chosen = true;
  }
  const double advice = std::min(0.2 * rep.rayleigh_time, by_contact);
  const double ratio_r = rep.dt / rep.rayleigh_time, ratio_c = rep.contact_time / rep.dt;
  if (ratio_r > 0.5 || ratio_c < 10)
    throw Error(fmt::format("dt = {:.3g} s is beyond the stable range: it is {:.2f} Rayleigh times (T_R = {:.3g} s) "
                            "and resolves a contact (t_c = {:.3g} s at {:.3g} m/s) in {:.1f} steps; use dt <= {:.3g} s",
                            rep.dt, ratio_r, rep.rayleigh_time, rep.contact_time, rep.expected_speed, ratio_c, advice),
                sc.place_of("simulation.dt"), "simulation.dt");
  if (ratio_r > 0.2)
    rep.warnings.push_back(fmt::format("dt = {:.3g} s is {:.2f} Rayleigh times; 0.2 or less ({:.3g} s) is safer",
                                       rep.dt, ratio_r, 0.2 * rep.rayleigh_time));
  if (ratio_c < 30)
    rep.warnings.push_back(fmt::format("a contact at {:.3g} m/s lasts {:.3g} s = {:.1f} steps; 30 or more "
                                       "(dt <= {:.3g} s) resolves it well",
                                       rep.expected_speed, rep.contact_time, ratio_c, by_contact));
  rep.settle_dt = settle_time_step(sc, rep);
  softened_warnings(sc, rep.warnings);
  series_aliasing_warnings(sc, rep.warnings);
  return rep;
}

double settle_time_step(const Scenario &sc, const TimeStepReport &rep) {
  if (!sc.settle_dt) {
    // grains thrown faster than the bed's collisions: the run's step
    if (sc.initial_speed > rep.expected_speed) return rep.dt;
    return std::max(rep.dt, std::min(0.4 * rep.rayleigh_time, rep.contact_time / 12.0));
  }
  const double dt = *sc.settle_dt, ratio_r = dt / rep.rayleigh_time, ratio_c = rep.contact_time / dt;
  if (ratio_r > 0.5 || ratio_c < 10)
    throw Error(fmt::format("placement.settle_dt = {:.3g} s is beyond the stable range: it is {:.2f} Rayleigh times "
                            "(T_R = {:.3g} s) and resolves a contact (t_c = {:.3g} s at {:.3g} m/s) in {:.1f} steps; "
                            "use settle_dt <= {:.3g} s",
                            dt, ratio_r, rep.rayleigh_time, rep.contact_time, rep.expected_speed, ratio_c,
                            std::min(0.5 * rep.rayleigh_time, rep.contact_time / 10.0)),
                sc.place_of("placement.settle_dt"), "placement.settle_dt");
  return dt;
}

void series_aliasing_warnings(const Scenario &sc, std::vector<std::string> &warnings) {
  if (sc.series_every <= 0) return;
  for (const auto &v : sc.container.vibration) {
    if (v.frequency <= 0 || v.amplitude == 0) continue;
    const double period = 1.0 / v.frequency, r = sc.series_every / period;
    // series_every = (p/q) periods samples only q phases of the vibration, however long the run
    for (int q = 1; q <= 4; ++q) {
      const double p = std::round(r * q);
      if (p < 1 || std::abs(r * q - p) > 1e-6 * r * q) continue;
      const std::string what = q == 1 ? (p == 1 ? "equals" : fmt::format("is {:g} times", p))
                                      : (p == 1 ? fmt::format("is 1/{} of", q) : fmt::format("is {:g}/{} of", p, q));
      warnings.push_back(fmt::format(
          "output.series_every = {:.3g} s {} the vibration period {:.3g} s ({:g} Hz): series.csv then samples only "
          "{} phase{} of the cycle and the bed height and energy alias; an interval such as {:.3g} s samples every phase",
          sc.series_every, what, period, v.frequency, q, q == 1 ? "" : "s", 0.35 * period));
      break;
    }
  }
}

void softened_warnings(const Scenario &sc, std::vector<std::string> &warnings) {
  if (!sc.charging.enabled) return;
  for (const auto &m : sc.materials) {
    if (m.mechanical_youngs_modulus >= m.youngs_modulus) continue;
    // measured on the bundled PA/PC bed, two seeds each (docs/model.md section 3, "Softened-modulus correction")
    warnings.push_back(fmt::format(
        "material '{}' is softened {:.3g} times (mechanical_youngs_modulus) with charging on: the area correction "
        "is exact for one impact, but a softened bed collides less often. At E/100 the bundled PA/PC bed has 0.39 "
        "of the collisions a grain and charges to 0.78-0.81 of the real-modulus bed's q/m in its first 0.1 s: "
        "compare a short run at the real modulus before trusting rates",
        m.name, m.youngs_modulus / m.mechanical_youngs_modulus));
  }
}

}  // namespace tribo
