// The tangential spring with history and Coulomb cap, and the rolling torque,
// shared by the normal laws. The elongation xi is turned into the current
// tangent plane (keeping its length), grown by v_t dt, and shortened to the
// Coulomb limit when it binds (as LAMMPS' granular styles do).
#pragma once
#include <cmath>

#include "contact/laws/contact_geometry.hpp"
#include "contact/pair_material.hpp"

namespace tribo {

inline ContactForce tangential_and_rolling(const PairMaterial &pm, const ContactGeometry &g, ContactHistory &h,
                                           double dt, double fn, double kt, double eta_t) {
  const double vn = dot(g.v_rel, g.n);
  const Vec3 vt = g.v_rel - vn * g.n;

  // keep xi in the tangent plane as the contact rotates
  const double xi2 = norm2(h.xi);
  Vec3 xi = h.xi - dot(h.xi, g.n) * g.n;
  const double xi2_new = norm2(xi);
  if (xi2_new > 0) xi *= std::sqrt(xi2 / xi2_new);
  xi += vt * dt;

  Vec3 ft = -kt * xi - eta_t * vt;
  const double ft2 = norm2(ft);
  const double cap = pm.friction * fn;
  if (ft2 > cap * cap) {
    const double scale = cap / std::sqrt(ft2);
    ft *= scale;
    xi = (kt > 0) ? -(1.0 / kt) * (ft + eta_t * vt) : Vec3{};
  }
  h.xi = xi;

  ContactForce out;
  out.normal = fn;
  out.tangential = ft;
  out.force = fn * g.n + ft;
  if (pm.rolling_friction > 0) {
    const Vec3 wr = g.w_rel - dot(g.w_rel, g.n) * g.n;
    const double wr2 = norm2(wr);
    if (wr2 > 0) out.rolling = (-pm.rolling_friction * g.r_star * fn / std::sqrt(wr2)) * wr;
  }
  return out;
}

}  // namespace tribo
