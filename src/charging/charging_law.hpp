// Contact charging, seed equations 1 and 2 (docs/model.md section 3):
//   sigma_ij = eps0 / (delta_c e) (Phi_i - Phi_j - e delta_c E_ij . n_ij)
//   dq_i = -dA_ij sigma_ij,   dq_j = +dA_ij sigma_ij
// With V = Phi / e in volts: dq_i = -dA eps0/delta_c (V_i - V_j - delta_c E.n).
// Electrons go to the higher work function, so i charges negative when V_i > V_j.
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace tribo {

enum class TransferRule { Growing, NewArea, Reversible };
enum class AreaModel { Hertz, Geometric };
enum class AreaCorrection { Impact, Static, None };

struct ChargingLaw {
  double cutoff = 5e-7;           // delta_c (m)
  double eps_over_cutoff = 0;     // eps0 / delta_c times the speed-up factor (F/m^2)
  TransferRule rule = TransferRule::Growing;
  AreaModel area = AreaModel::Hertz;

  // The area change that exchanges charge this step, from the area now, the
  // area at the last step and the largest area of this contact before now.
  double effective_growth(double area_now, double area_before, double area_peak) const {
    switch (rule) {
      case TransferRule::Growing: return growth<TransferRule::Growing>(area_now, area_before, area_peak);
      case TransferRule::NewArea: return growth<TransferRule::NewArea>(area_now, area_before, area_peak);
      case TransferRule::Reversible: return growth<TransferRule::Reversible>(area_now, area_before, area_peak);
    }
    return 0.0;
  }
  // the same for a rule known at compile time (the batch's loop, one per rule)
  template <TransferRule Rule>
  static double growth(double area_now, double area_before, double area_peak) {
    if constexpr (Rule == TransferRule::Growing) return std::max(0.0, area_now - area_before);
    else if constexpr (Rule == TransferRule::NewArea) return std::max(0.0, area_now - area_peak);
    else return area_now - area_before;
  }
  // Charge gained by i for an area change dA, with E.n the field at the contact along n_ij.
  double exchanged(double d_area, double v_i, double v_j, double e_n) const {
    return -d_area * eps_over_cutoff * (v_i - v_j - cutoff * e_n);
  }
};

// Contact area of two spheres: Hertz pi R* delta, or the circle where the
// undeformed spheres intersect, pi (R_i^2 - d_i^2), d_i = (r^2 + R_i^2 - R_j^2) / 2r.
inline double pair_contact_area(AreaModel model, double r_star, double delta, double r, double ri, double rj) {
  if (model == AreaModel::Hertz) return std::numbers::pi * r_star * delta;
  const double d = (r * r + ri * ri - rj * rj) / (2 * r);
  return std::numbers::pi * std::max(0.0, ri * ri - d * d);
}
// A sphere on a plane at distance `dist` from its centre.
inline double wall_contact_area(AreaModel model, double radius, double delta, double dist) {
  if (model == AreaModel::Hertz) return std::numbers::pi * radius * delta;
  return std::numbers::pi * std::max(0.0, radius * radius - dist * dist);
}

// Factor that turns the contact area at the softened (mechanical) modulus into
// the area at the real one: a ~ E*^(-1/5) at a given impact speed, a ~ E*^(-1/3)
// under a given load.
inline double area_correction_factor(AreaCorrection c, double e_star_real, double e_star_mechanical) {
  const double ratio = e_star_real / e_star_mechanical;
  switch (c) {
    case AreaCorrection::Impact: return std::pow(ratio, -0.4);
    case AreaCorrection::Static: return std::pow(ratio, -2.0 / 3.0);
    case AreaCorrection::None: return 1.0;
  }
  return 1.0;
}

}  // namespace tribo
