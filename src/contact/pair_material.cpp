#include "contact/pair_material.hpp"

#include <cmath>

#include "charging/charging_law.hpp"
#include "laws/registry.hpp"
#include "laws/restitution.hpp"

namespace tribo {

double effective_modulus(const MaterialSpec &a, const MaterialSpec &b, bool real) {
  const double ea = real ? a.youngs_modulus : a.mechanical_youngs_modulus;
  const double eb = real ? b.youngs_modulus : b.mechanical_youngs_modulus;
  return 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / ea + (1 - b.poisson_ratio * b.poisson_ratio) / eb);
}

double effective_shear_modulus(const MaterialSpec &a, const MaterialSpec &b) {
  const double ga = 2 * (2 - a.poisson_ratio) * (1 + a.poisson_ratio) / a.mechanical_youngs_modulus;
  const double gb = 2 * (2 - b.poisson_ratio) * (1 + b.poisson_ratio) / b.mechanical_youngs_modulus;
  return 1.0 / (ga + gb);
}

PairTable make_pair_table(const Scenario &sc) {
  PairTable t;
  t.n = static_cast<int>(sc.materials.size());
  t.pairs.resize(static_cast<std::size_t>(t.n * t.n));
  for (const auto &m : sc.materials) t.work_function.push_back(m.work_function);
  const DampingLaw law = contact_law(sc.contact.model).damping;
  for (int a = 0; a < t.n; ++a)
    for (int b = 0; b < t.n; ++b) {
      PairMaterial p;
      const auto &ma = sc.materials[static_cast<std::size_t>(a)];
      const auto &mb = sc.materials[static_cast<std::size_t>(b)];
      p.e_star = effective_modulus(ma, mb, false);
      p.e_star_real = effective_modulus(ma, mb, true);
      p.g_star = effective_shear_modulus(ma, mb);
      p.restitution = sc.contact.restitution;
      p.friction = sc.contact.friction;
      p.rolling_friction = sc.contact.rolling_friction;
      for (const auto &o : sc.contact.pairs)
        if ((o.a == a && o.b == b) || (o.a == b && o.b == a)) {
          p.restitution = o.restitution.value_or(p.restitution);
          p.friction = o.friction.value_or(p.friction);
          p.rolling_friction = o.rolling_friction.value_or(p.rolling_friction);
        }
      // the calibration integrates a collision: once per unordered pair
      p.set_damping(b < a ? t.pairs[static_cast<std::size_t>(b * t.n + a)].alpha : alpha_for_restitution(law, p.restitution));
      p.kn = sc.contact.stiffness.value_or(0.0);
      p.kt = p.kn * sc.contact.tangential_stiffness_ratio;
      using C = ChargingSpec::Correction;
      const auto corr = sc.charging.correction == C::Impact   ? AreaCorrection::Impact
                        : sc.charging.correction == C::Static ? AreaCorrection::Static
                                                              : AreaCorrection::None;
      p.area_factor = area_correction_factor(corr, p.e_star_real, p.e_star);
      t.pairs[static_cast<std::size_t>(a * t.n + b)] = p;
    }
  return t;
}

}  // namespace tribo
