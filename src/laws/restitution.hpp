// Calibration of the damping coefficient alpha so that one collision of the
// contact law shows exactly the requested restitution (docs/model.md section 1).
//
// With overlap delta = L x and time t = T tau, both laws reduce to
//   x'' = -max(0, x^p + alpha x^q x'),   x(0) = 0, x'(0) = 1,
// Hertz p = 3/2, q = 1/4 (eta_n = alpha sqrt(m* 4/3 E* sqrt(R*)), force eta_n delta^1/4 v);
// linear p = 1, q = 0 (eta_n = alpha sqrt(m* k_n)). The restitution is -x' when
// x returns to 0, independent of impact speed and of the material constants.
#pragma once

namespace tribo {

struct DampingLaw {
  double p;  // elastic exponent
  double q;  // damping exponent
};
inline constexpr DampingLaw kHertzDamping{1.5, 0.25};
inline constexpr DampingLaw kLinearDamping{1.0, 0.0};

// Restitution of one dimensionless collision with damping alpha.
double restitution_for_alpha(DampingLaw law, double alpha);
// The alpha that yields restitution e (0 < e <= 1); alpha(1) = 0.
double alpha_for_restitution(DampingLaw law, double e);

}  // namespace tribo
