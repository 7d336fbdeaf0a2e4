// The air's force on a granule, with no coupling back to the air (docs/model.md,
// "Air"): Schiller-Naumann drag
//   F = 1/2 rho C_d pi r^2 |u - v| (u - v),  Re = rho |u - v| 2 r / mu,
//   C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above,
// which goes to Stokes' 6 pi mu r (u - v) as Re -> 0; and buoyancy, rho V g upwards.
#pragma once
#include <cmath>
#include <numbers>

#include "core/vec3.hpp"

namespace tribo {

inline double schiller_naumann_cd(double re) {
  return re < 1000 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
}

// On a sphere of radius r moving at v in air of density rho, viscosity mu, moving at u.
inline Vec3 drag_force(double rho, double mu, Vec3 u, double r, Vec3 v) {
  const Vec3 rel = u - v;
  const double speed = norm(rel);
  if (speed == 0) return {};
  const double re = rho * speed * 2 * r / mu;
  // (C_d |u - v| written out, so that it stays finite as Re -> 0: 24 mu / (rho 2 r) (1 + ...))
  const double cd_speed = re < 1000 ? 12.0 * mu / (rho * r) * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * speed;
  return (0.5 * rho * cd_speed * std::numbers::pi * r * r) * rel;
}

// Buoyancy on a sphere of radius r in air of density rho, gravity g along -z: up.
inline double buoyancy_force(double rho, double r, double g) {
  return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r * g;
}

}  // namespace tribo
