// Hertz normal force with speed-independent restitution, Mindlin tangential
// spring with history and Coulomb cap, optional constant rolling torque.
// docs/model.md section 1:
//   F_n = 4/3 E* sqrt(R*) delta^3/2 - eta_n delta^1/4 (v.n),  eta_n = alpha sqrt(m* 4/3 E* sqrt(R*))
//   k_t = 8 G* sqrt(R* delta),  F_t = -k_t xi - eta_t v_t,  eta_t = alpha sqrt(m* k_t),  |F_t| <= mu F_n
#pragma once
#include <array>
#include <cmath>
#include <string_view>

#include "laws/contact_geometry.hpp"
#include "laws/contact_model.hpp"
#include "laws/law_traits.hpp"
#include "laws/pair_material.hpp"
#include "laws/restitution.hpp"
#include "laws/tangential.hpp"

namespace tribo {

struct PairBatch;

struct HertzMindlin {
  static constexpr ContactModel model = ContactModel::HertzMindlin;
  static constexpr std::string_view name = "hertz-mindlin";  // contact.model
  // none besides the materials' moduli, which every scenario has
  static constexpr std::array<LawParameter, 0> parameters{};
  static constexpr DampingLaw damping = kHertzDamping;

  // Hertz's contact time at the impact speed, 2.868 rounded (docs/model.md section 2)
  static double contact_time(const ImpactEstimate &c) {
    return 2.87 * std::pow(c.m_star * c.m_star / (c.r_star * c.e_star * c.e_star * c.speed), 0.2);
  }

  static ContactForce force(const PairMaterial &pm, const ContactGeometry &g, ContactHistory &h, double dt) {
    const double s = std::sqrt(g.r_star * g.delta);  // contact radius a
    const double kn_eff = 4.0 / 3.0 * pm.e_star * s;  // F_el = kn_eff * delta
    // both dampings are alpha sqrt(m* k) with k proportional to a: one root for the two
    const double root = std::sqrt(g.m_star * s);
    const double vn = dot(g.v_rel, g.n);
    double fn = kn_eff * g.delta - pm.damping_n * root * vn;
    fn = fn > 0 ? fn : 0.0;  // no tension
    const double kt = 8.0 * pm.g_star * s;
    const double eta_t = pm.damping_t * root;
    return tangential_and_rolling(pm, g, h, dt, fn, kt, eta_t);
  }

  // force() at every contact of a batch, compiled for wider vectors (contact/pair_batch.cpp)
  static void batch(PairBatch &b, double dt);
};

}  // namespace tribo
