// Linear spring-dashpot normal force, the same tangential spring and rolling
// torque as Hertz-Mindlin (docs/model.md section 1):
//   F_n = k_n delta - alpha sqrt(m* k_n) (v.n),  F_t = -k_t xi - alpha sqrt(m* k_t) v_t,  |F_t| <= mu F_n
#pragma once
#include <array>
#include <cmath>
#include <numbers>
#include <string_view>

#include "laws/contact_geometry.hpp"
#include "laws/contact_model.hpp"
#include "laws/law_traits.hpp"
#include "laws/pair_material.hpp"
#include "laws/restitution.hpp"
#include "laws/tangential.hpp"

namespace tribo {

struct PairBatch;

struct LinearSpringDashpot {
  static constexpr ContactModel model = ContactModel::Linear;
  static constexpr std::string_view name = "linear";  // contact.model
  // k_n; k_t is k_n times contact.tangential_stiffness_ratio, which has a default
  static constexpr std::array<LawParameter, 1> parameters{{{"contact.stiffness", "N/m"}}};
  static constexpr DampingLaw damping = kLinearDamping;

  // the undamped half period, the same at every impact speed
  static double contact_time(const ImpactEstimate &c) { return std::numbers::pi * std::sqrt(c.m_star / c.stiffness); }

  static ContactForce force(const PairMaterial &pm, const ContactGeometry &g, ContactHistory &h, double dt) {
    const double vn = dot(g.v_rel, g.n);
    double fn = pm.kn * g.delta - pm.alpha * std::sqrt(g.m_star * pm.kn) * vn;
    fn = fn > 0 ? fn : 0.0;
    const double eta_t = pm.alpha * std::sqrt(g.m_star * pm.kt);
    return tangential_and_rolling(pm, g, h, dt, fn, pm.kt, eta_t);
  }

  // force() at every contact of a batch, compiled for wider vectors (contact/pair_batch.cpp)
  static void batch(PairBatch &b, double dt);
};

}  // namespace tribo
