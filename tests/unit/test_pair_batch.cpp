// The batch kernel (vector instructions, and AVX2 / AVX-512 clones where the
// processor has them) must give the very bits of the law called one contact at
// a time: the pair loop uses one, the wall loop the other, and results must not
// depend on where a contact falls in a batch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "laws/hertz_mindlin.hpp"
#include "contact/pair_batch.hpp"
#include "laws/restitution.hpp"
#include "core/rng.hpp"

using namespace tribo;

namespace {

// `uniform`: the batch is told every contact has pm (no per-contact copy); `area`: the area model
template <typename Law>
void expect_batch_equals_single(PairMaterial pm, bool uniform, AreaModel area) {
  Rng rng(7);
  PairBatch b;
  b.uniform = uniform ? &pm : nullptr;
  b.area_model = area;
  b.n = PairBatch::kSize - 3;  // a remainder too
  for (int q = 0; q < b.n; ++q) {
    b.ri[q] = 1.5e-3 * (1 + 0.2 * rng.uniform());
    b.rj[q] = 1.5e-3 * (1 + 0.2 * rng.uniform());
    b.mi[q] = 1.7e-5 * (1 + rng.uniform());
    b.mj[q] = 1.7e-5 * (1 + rng.uniform());
    const double r = (b.ri[q] + b.rj[q]) * (1 - 1e-3 * rng.uniform());
    const Vec3 n = Vec3{rng.normal(), rng.normal(), rng.normal()} * 1.0;
    const Vec3 d = n * (r / norm(n));
    b.dx[q] = d.x, b.dy[q] = d.y, b.dz[q] = d.z;
    b.vx[q] = rng.normal(), b.vy[q] = rng.normal(), b.vz[q] = rng.normal();
    b.wix[q] = 100 * rng.normal(), b.wiy[q] = 100 * rng.normal(), b.wiz[q] = 100 * rng.normal();
    b.wjx[q] = 100 * rng.normal(), b.wjy[q] = 100 * rng.normal(), b.wjz[q] = 100 * rng.normal();
    // some contacts with a history, some that slide (a long one), some fresh
    const double xi = q % 3 == 0 ? 0.0 : (q % 3 == 1 ? 1e-7 : 1e-4);
    b.xix[q] = xi * rng.normal(), b.xiy[q] = xi * rng.normal(), b.xiz[q] = xi * rng.normal();
    if (!uniform) b.set_material(q, pm);
  }
  PairBatch in = b;
  pair_forces<Law>(b, 1e-6);
  int slid = 0;
  for (int q = 0; q < in.n; ++q) {
    const Vec3 d{in.dx[q], in.dy[q], in.dz[q]};
    const double r = std::sqrt(norm2(d));
    const Vec3 nrm = d * (1.0 / r);
    const double delta = in.ri[q] + in.rj[q] - r;
    const double li = in.ri[q] - 0.5 * delta, lj = in.rj[q] - 0.5 * delta;
    const Vec3 wi{in.wix[q], in.wiy[q], in.wiz[q]}, wj{in.wjx[q], in.wjy[q], in.wjz[q]};
    ContactGeometry g;
    g.delta = delta;
    g.n = nrm;
    g.v_rel = Vec3{in.vx[q], in.vy[q], in.vz[q]} - cross(li * wi + lj * wj, nrm);
    g.w_rel = wi - wj;
    g.r_star = in.ri[q] * in.rj[q] / (in.ri[q] + in.rj[q]);
    g.m_star = in.mi[q] * in.mj[q] / (in.mi[q] + in.mj[q]);
    ContactHistory h;
    h.xi = {in.xix[q], in.xiy[q], in.xiz[q]};
    const ContactForce cf = Law::force(pm, g, h, 1e-6);
    const Vec3 c = cross(nrm, cf.tangential);
    const Vec3 ti = -li * c + cf.rolling, tj = -lj * c - cf.rolling;
    const double area_single = pm.area_factor * pair_contact_area(area, g.r_star, delta, r, in.ri[q], in.rj[q]);
    const double single[] = {cf.force.x, cf.force.y, cf.force.z, ti.x, ti.y, ti.z, tj.x, tj.y, tj.z,
                             h.xi.x, h.xi.y, h.xi.z, delta, r, area_single, delta / std::min(in.ri[q], in.rj[q])};
    const double batch[] = {b.fx[q], b.fy[q], b.fz[q], b.tix[q], b.tiy[q], b.tiz[q], b.tjx[q], b.tjy[q], b.tjz[q],
                            b.xix[q], b.xiy[q], b.xiz[q], b.delta[q], b.r[q], b.area[q], b.overlap_ratio[q]};
    EXPECT_GT(b.area[q], 0);
    EXPECT_EQ(std::memcmp(single, batch, sizeof single), 0) << "contact " << q;
    slid += norm2(cf.tangential) >= 0.999999 * (pm.friction * cf.normal) * (pm.friction * cf.normal) && cf.normal > 0;
  }
  EXPECT_GT(slid, 0);  // the Coulomb cap was exercised
}

PairMaterial material() {
  PairMaterial pm;
  pm.e_star = 1.37e9;
  pm.g_star = 0.5e9;
  pm.friction = 0.5;
  pm.rolling_friction = 0.01;
  pm.kn = 2e4;
  pm.kt = 1e4;
  pm.set_damping(alpha_for_restitution(kHertzDamping, 0.8));
  pm.area_factor = 0.37;
  return pm;
}

}  // namespace

TEST(PairBatch, HertzMindlinGivesTheBitsOfOneContactAtATime) {
  expect_batch_equals_single<HertzMindlin>(material(), false, AreaModel::Hertz);
}

TEST(PairBatch, LinearGivesTheBitsOfOneContactAtATime) {
  expect_batch_equals_single<LinearSpringDashpot>(material(), false, AreaModel::Geometric);
}

// one material pair for the whole batch, read once instead of per contact
TEST(PairBatch, AUniformMaterialGivesTheSameBits) {
  expect_batch_equals_single<HertzMindlin>(material(), true, AreaModel::Geometric);
  expect_batch_equals_single<LinearSpringDashpot>(material(), true, AreaModel::Hertz);
}

// The batch's charge exchange against the charging law called one contact at a
// time (seed equation 2, with the field along n at the contact point written
// out: the external field, the pair's own charges at their centres, and the
// others' field), for every transfer rule, with and without a field that
// varies in space and the particles' own field; the same bits.
TEST(PairBatch, ChargeExchangeGivesTheBitsOfTheLawAtOneContact) {
  for (TransferRule rule : {TransferRule::Growing, TransferRule::NewArea, TransferRule::Reversible})
    for (int mode = 0; mode < 4; ++mode) {
      Rng rng(13 + mode);
      BatchCharging c;
      c.law.rule = rule;
      c.law.cutoff = 4e-7;
      c.law.eps_over_cutoff = 8.854e-12 / 4e-7 * 30;
      c.e_uniform = Vec3{1e4, -2e4, 5e4};
      c.local_field = mode & 1;
      c.particle_field = mode & 2;
      PairBatch b;
      b.n = PairBatch::kSize - 5;
      for (int q = 0; q < b.n; ++q) {
        const Vec3 n = Vec3{rng.normal(), rng.normal(), rng.normal()};
        const Vec3 u = n * (1 / norm(n));
        b.nx[q] = u.x, b.ny[q] = u.y, b.nz[q] = u.z;
        b.ri[q] = 1.5e-3 * (1 + 0.2 * rng.uniform()), b.rj[q] = 1.5e-3 * (1 + 0.2 * rng.uniform());
        b.delta[q] = 2e-6 * rng.uniform(), b.r[q] = b.ri[q] + b.rj[q] - b.delta[q];
        b.area[q] = 3e-9 * rng.uniform(), b.area_before[q] = 3e-9 * rng.uniform();
        b.area_peak[q] = std::max(b.area_before[q], 3e-9 * rng.uniform());
        b.qi[q] = 1e-11 * rng.normal(), b.qj[q] = 1e-11 * rng.normal();
        b.vi[q] = 4.5 + rng.uniform(), b.vj[q] = 4.5 + rng.uniform();
        b.ex[q] = 1e5 * rng.normal(), b.ey[q] = 1e5 * rng.normal(), b.ez[q] = 1e5 * rng.normal();
        b.pex[q] = 1e5 * rng.normal(), b.pey[q] = 1e5 * rng.normal(), b.pez[q] = 1e5 * rng.normal();
      }
      pair_charges(b, c);
      for (int q = 0; q < b.n; ++q) {
        const Vec3 n{b.nx[q], b.ny[q], b.nz[q]};
        const Vec3 e_ext = c.local_field ? Vec3{b.ex[q], b.ey[q], b.ez[q]} : c.e_uniform;
        const double li = b.ri[q] - 0.5 * b.delta[q], lj = b.rj[q] - 0.5 * b.delta[q];
        // at the contact point, i's charge pushes along -n and j's along +n
        double e_n = dot(e_ext, n) + kCoulomb * (b.qj[q] / (lj * lj) - b.qi[q] / (li * li));
        // the others' field at the contact point (charging/contact_field.hpp, tests/unit/test_contact_field.cpp)
        if (c.particle_field) e_n += dot(Vec3{b.pex[q], b.pey[q], b.pez[q]}, n);
        const double grow = c.law.effective_growth(b.area[q], b.area_before[q], b.area_peak[q]);
        const double expect = c.law.exchanged(grow, b.vi[q], b.vj[q], e_n);
        EXPECT_EQ(std::memcmp(&b.dq[q], &expect, sizeof expect), 0)
            << "rule " << static_cast<int>(rule) << " mode " << mode << " contact " << q << ": " << b.dq[q] << " vs " << expect;
      }
    }
}
