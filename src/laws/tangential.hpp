// The tangential spring with history and Coulomb cap, and the rolling torque,
// shared by the normal laws. The elongation xi is turned into the current
// tangent plane (keeping its length), grown by v_t dt, and shortened to the
// Coulomb limit when it binds (as LAMMPS' granular styles do).
//
// Written without branches: every root and division is taken, on a harmless
// operand where its result is not wanted, and the choices are selects, so that
// a loop over a batch of contacts compiles to vector instructions.
#pragma once
#include <cmath>

#include "laws/contact_geometry.hpp"
#include "laws/pair_material.hpp"

namespace tribo {

inline Vec3 select(bool c, const Vec3 &a, const Vec3 &b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

inline ContactForce tangential_and_rolling(const PairMaterial &pm, const ContactGeometry &g, ContactHistory &h,
                                           double dt, double fn, double kt, double eta_t) {
  const double vn = dot(g.v_rel, g.n);
  const Vec3 vt = g.v_rel - vn * g.n;

  // keep xi in the tangent plane as the contact rotates
  const double xi2 = norm2(h.xi);
  Vec3 xi = h.xi - dot(h.xi, g.n) * g.n;
  const double xi2_new = norm2(xi);
  const bool turned = xi2_new > 0;
  const double keep = std::sqrt(xi2 / (turned ? xi2_new : 1.0));
  xi *= turned ? keep : 1.0;
  xi += vt * dt;

  Vec3 ft = -kt * xi - eta_t * vt;
  const double ft2 = norm2(ft);
  const double cap = pm.friction * fn;
  const bool slides = ft2 > cap * cap;  // (then ft2 > 0)
  const double shorten = cap / std::sqrt(slides ? ft2 : 1.0);
  ft *= slides ? shorten : 1.0;
  const double inv_kt_raw = 1.0 / (kt > 0 ? kt : 1.0);
  const double inv_kt = kt > 0 ? inv_kt_raw : 0.0;
  h.xi = select(slides, -inv_kt * (ft + eta_t * vt), xi);

  ContactForce out;
  out.normal = fn;
  out.tangential = ft;
  out.force = fn * g.n + ft;
  const Vec3 wr = g.w_rel - dot(g.w_rel, g.n) * g.n;
  const double wr2 = norm2(wr);
  const bool rolls = (pm.rolling_friction > 0) & (wr2 > 0);
  const double torque = -pm.rolling_friction * g.r_star * fn / std::sqrt(rolls ? wr2 : 1.0);
  out.rolling = select(rolls, torque * wr, Vec3{});
  return out;
}

}  // namespace tribo
