// Effective constants of one pair of materials, as the contact laws read them
// (docs/model.md section 1): E*, G*, the calibrated damping alpha, friction.
#pragma once

namespace tribo {

struct PairMaterial {
  double e_star = 0;          // Pa, from the mechanical moduli
  double g_star = 0;          // Pa
  double e_star_real = 0;     // Pa, from the real moduli (charging area)
  double alpha = 0;           // damping coefficient giving the pair's restitution
  double restitution = 0;
  double friction = 0;
  double rolling_friction = 0;
  double kn = 0;              // N/m, linear model
  double kt = 0;              // N/m, linear model
  double area_factor = 1;     // charging area at the real modulus / area at the mechanical one
  // Hertz-Mindlin damping, eta = damping_n sqrt(m* a) and damping_t sqrt(m* a) with
  // a = sqrt(R* delta): alpha sqrt(4/3 E*) and alpha sqrt(8 G*) (set_damping())
  double damping_n = 0, damping_t = 0;

  void set_damping(double damping_alpha);  // alpha and the two factors
};

}  // namespace tribo
