// A batch of particle-particle contacts in structure-of-arrays form. The
// contacts are independent, so the law's loop over them compiles to vector
// instructions, and the long chain of roots and divisions of one contact
// overlaps with the next ones' instead of running alone.
//
// A contact's result does not depend on its place in a batch: the same
// operations run on it in the vector body and in the scalar remainder.
#pragma once
#include <cmath>

#include "contact/laws/contact_geometry.hpp"
#include "contact/pair_material.hpp"

namespace tribo {

struct PairBatch {
  static constexpr int kSize = 32;
  int n = 0;
  // in: the pair (i, j) as the pair loop sees it
  double dx[kSize], dy[kSize], dz[kSize];  // X_i - X_j, minimum image
  double ri[kSize], rj[kSize], mi[kSize], mj[kSize];
  double vx[kSize], vy[kSize], vz[kSize];  // v_i - v_j
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  double e_star[kSize], g_star[kSize], damping_n[kSize], damping_t[kSize], friction[kSize], rolling[kSize];
  double kn[kSize], kt[kSize], alpha[kSize];
  // in and out: the tangential elongation
  double xix[kSize], xiy[kSize], xiz[kSize];
  // out
  double fx[kSize], fy[kSize], fz[kSize];     // on i (j gets -f)
  double tix[kSize], tiy[kSize], tiz[kSize];  // torque on i
  double tjx[kSize], tjy[kSize], tjz[kSize];  // torque on j
  double nx[kSize], ny[kSize], nz[kSize];     // unit normal from j to i
  double delta[kSize], r[kSize], r_star[kSize];

  void set_material(int q, const PairMaterial &pm) {
    e_star[q] = pm.e_star;
    g_star[q] = pm.g_star;
    damping_n[q] = pm.damping_n;
    damping_t[q] = pm.damping_t;
    friction[q] = pm.friction;
    rolling[q] = pm.rolling_friction;
    kn[q] = pm.kn;
    kt[q] = pm.kt;
    alpha[q] = pm.alpha;
  }
};

// The law at every contact of the batch (model.md section 1): forces, torques,
// and the new elongations. Compiled also for wider vectors, taken where the
// processor has them; the results are the same bits (no fused multiply-adds:
// ISO C++ mode contracts none).
template <typename Law>
__attribute__((target_clones("avx512f", "avx2", "default"))) void pair_forces(PairBatch &b, double dt) {
  const int n = b.n;
#pragma GCC ivdep
  for (int q = 0; q < n; ++q) {
    const Vec3 d{b.dx[q], b.dy[q], b.dz[q]};
    const double r = std::sqrt(norm2(d));
    const Vec3 nrm = d * (1.0 / r);
    const double rsum = b.ri[q] + b.rj[q];
    const double delta = rsum - r;
    const double li = b.ri[q] - 0.5 * delta, lj = b.rj[q] - 0.5 * delta;
    const Vec3 wi{b.wix[q], b.wiy[q], b.wiz[q]}, wj{b.wjx[q], b.wjy[q], b.wjz[q]};
    ContactGeometry g;
    g.delta = delta;
    g.n = nrm;
    g.v_rel = Vec3{b.vx[q], b.vy[q], b.vz[q]} - cross(li * wi + lj * wj, nrm);
    g.w_rel = wi - wj;
    g.r_star = b.ri[q] * b.rj[q] / rsum;
    g.m_star = b.mi[q] * b.mj[q] / (b.mi[q] + b.mj[q]);
    PairMaterial pm;
    pm.e_star = b.e_star[q];
    pm.g_star = b.g_star[q];
    pm.damping_n = b.damping_n[q];
    pm.damping_t = b.damping_t[q];
    pm.friction = b.friction[q];
    pm.rolling_friction = b.rolling[q];
    pm.kn = b.kn[q];
    pm.kt = b.kt[q];
    pm.alpha = b.alpha[q];
    ContactHistory h;
    h.xi = Vec3{b.xix[q], b.xiy[q], b.xiz[q]};
    const ContactForce cf = Law::force(pm, g, h, dt);
    const Vec3 c = cross(nrm, cf.tangential);
    const Vec3 ti = -li * c + cf.rolling, tj = -lj * c - cf.rolling;
    b.xix[q] = h.xi.x;
    b.xiy[q] = h.xi.y;
    b.xiz[q] = h.xi.z;
    b.fx[q] = cf.force.x;
    b.fy[q] = cf.force.y;
    b.fz[q] = cf.force.z;
    b.tix[q] = ti.x;
    b.tiy[q] = ti.y;
    b.tiz[q] = ti.z;
    b.tjx[q] = tj.x;
    b.tjy[q] = tj.y;
    b.tjz[q] = tj.z;
    b.nx[q] = nrm.x;
    b.ny[q] = nrm.y;
    b.nz[q] = nrm.z;
    b.delta[q] = delta;
    b.r[q] = r;
    b.r_star[q] = g.r_star;
  }
}

}  // namespace tribo
