// A batch of particle-particle contacts in structure-of-arrays form. The
// contacts are independent, so the law's loop over them compiles to vector
// instructions, and the long chain of roots and divisions of one contact
// overlaps with the next ones' instead of running alone.
//
// A contact's result does not depend on its place in a batch: the same
// operations run on it in the vector body and in the scalar remainder.
#pragma once

#include "charging/charging_law.hpp"
#include "laws/contact_geometry.hpp"
#include "laws/registry.hpp"
#include "contact/pair_material.hpp"

namespace tribo {

// (aligned to cache lines: the threads' batches sit side by side and must not share one)
struct alignas(64) PairBatch {
  static constexpr int kSize = 32;
  int n = 0;
  // in: every contact's material pair is *uniform (then set_material() is not called), or null
  const PairMaterial *uniform = nullptr;
  AreaModel area_model = AreaModel::Hertz;  // the charging law's contact area
  // in: the pair (i, j) as the pair loop sees it
  double dx[kSize], dy[kSize], dz[kSize];  // X_i - X_j, minimum image
  double ri[kSize], rj[kSize], mi[kSize], mj[kSize];
  double vx[kSize], vy[kSize], vz[kSize];  // v_i - v_j
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  double e_star[kSize], g_star[kSize], damping_n[kSize], damping_t[kSize], friction[kSize], rolling[kSize];
  double kn[kSize], kt[kSize], alpha[kSize], area_factor[kSize];
  // in and out: the tangential elongation
  double xix[kSize], xiy[kSize], xiz[kSize];
  // out
  double fx[kSize], fy[kSize], fz[kSize];     // on i (j gets -f)
  double tix[kSize], tiy[kSize], tiz[kSize];  // torque on i
  double tjx[kSize], tjy[kSize], tjz[kSize];  // torque on j
  double nx[kSize], ny[kSize], nz[kSize];     // unit normal from j to i
  double delta[kSize], r[kSize], r_star[kSize];
  double area[kSize];           // contact area (pair_contact_area() times the material's area_factor)
  double overlap_ratio[kSize];  // delta / min(R_i, R_j)
  // charging, in (only when the step exchanges charge): the pair's charges (C) and work functions (V),
  // the contact's area at the last step and its peak, the external field at the contact (when it
  // varies in space; else BatchCharging's uniform one), the field of the other charges at the contact point
  double qi[kSize], qj[kSize], vi[kSize], vj[kSize], area_before[kSize], area_peak[kSize];
  double ex[kSize], ey[kSize], ez[kSize], pex[kSize], pey[kSize], pez[kSize];
  double dq[kSize];  // out: the charge i gains, and j loses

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
    area_factor[q] = pm.area_factor;
  }
  // what set_material() stored, as the law reads it
  PairMaterial material(int q) const {
    PairMaterial pm;
    pm.e_star = e_star[q];
    pm.g_star = g_star[q];
    pm.damping_n = damping_n[q];
    pm.damping_t = damping_t[q];
    pm.friction = friction[q];
    pm.rolling_friction = rolling[q];
    pm.kn = kn[q];
    pm.kt = kt[q];
    pm.alpha = alpha[q];
    return pm;
  }
};

// What the batch's charging needs besides its arrays.
struct BatchCharging {
  ChargingLaw law;
  Vec3 e_uniform;               // the external field, where it does not vary in space
  bool local_field = false;     // the external field is in ex, ey, ez
  bool particle_field = false;  // the particles' own field is in pex, pey, pez
};
// The charge exchanged at every contact of the batch (docs/model.md section 3), after
// the law has filled the normals, overlaps and areas: dq, the bits of ChargingLaw
// at one contact (tests/unit/test_pair_batch.cpp).
void pair_charges(PairBatch &b, const BatchCharging &c);

// The law at every contact of the batch (docs/model.md section 1): forces, torques,
// the new elongations, and the contact areas (Law::batch, in pair_batch.cpp).
template <typename Law>
void pair_forces(PairBatch &b, double dt) {
  static_assert(is_contact_law<Law>, "a contact law needs its row in laws/registry.hpp");
  Law::batch(b, dt);
}

}  // namespace tribo
