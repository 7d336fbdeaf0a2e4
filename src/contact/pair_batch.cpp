#include "contact/pair_batch.hpp"

#include <algorithm>
#include <cmath>

#include "core/simd.hpp"

namespace tribo {
namespace {

// The loop over the batch, for one law; inlined into each clone below, so that
// each compiles it for its own vector width.
template <typename Law, bool Uniform, AreaModel Area>
__attribute__((always_inline)) inline void batch_law(PairBatch &b, double dt) {
  const int n = b.n;
  // copied out: the loop's stores could otherwise change it, as far as the compiler knows
  const PairMaterial uniform = Uniform ? *b.uniform : PairMaterial{};
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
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
    const PairMaterial pm = Uniform ? uniform : b.material(q);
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
    b.area[q] = (Uniform ? uniform.area_factor : b.area_factor[q]) *
                pair_contact_area(Area, g.r_star, delta, r, b.ri[q], b.rj[q]);
    b.overlap_ratio[q] = delta / std::min(b.ri[q], b.rj[q]);
  }
}

// one loop for each case, none with a test inside
template <typename Law>
__attribute__((always_inline)) inline void batch_law(PairBatch &b, double dt) {
  constexpr AreaModel H = AreaModel::Hertz, G = AreaModel::Geometric;
  if (b.area_model == H) b.uniform ? batch_law<Law, true, H>(b, dt) : batch_law<Law, false, H>(b, dt);
  else b.uniform ? batch_law<Law, true, G>(b, dt) : batch_law<Law, false, G>(b, dt);
}

// The field along the normal at the contact point: the external field (the mean of the two centres'
// where it varies), the pair's own charges at their centres, and when the particles' field is on, the
// field of the others there (charging/contact_field.hpp, in pex, pey, pez). Then seed equation 2.
template <TransferRule Rule, bool Local, bool Particle>
__attribute__((always_inline)) inline void batch_charges(PairBatch &b, const BatchCharging &c) {
  const ChargingLaw law = c.law;
  const double ux = c.e_uniform.x, uy = c.e_uniform.y, uz = c.e_uniform.z;
  for (int q = 0; q < b.n; ++q) {
    const double grow = ChargingLaw::growth<Rule>(b.area[q], b.area_before[q], b.area_peak[q]);
    const double nx = b.nx[q], ny = b.ny[q], nz = b.nz[q];
    const double li = b.ri[q] - 0.5 * b.delta[q], lj = b.rj[q] - 0.5 * b.delta[q];
    const double q_i = b.qi[q], q_j = b.qj[q];
    const double ex = Local ? b.ex[q] : ux, ey = Local ? b.ey[q] : uy, ez = Local ? b.ez[q] : uz;
    double e_n = (ex * nx + ey * ny + ez * nz) + kCoulomb * (q_j / (lj * lj) - q_i / (li * li));
    if constexpr (Particle) e_n += b.pex[q] * nx + b.pey[q] * ny + b.pez[q] * nz;
    b.dq[q] = law.exchanged(grow, b.vi[q], b.vj[q], e_n);
  }
}

template <TransferRule Rule>
__attribute__((always_inline)) inline void batch_charges(PairBatch &b, const BatchCharging &c) {
  if (c.local_field) c.particle_field ? batch_charges<Rule, true, true>(b, c) : batch_charges<Rule, true, false>(b, c);
  else c.particle_field ? batch_charges<Rule, false, true>(b, c) : batch_charges<Rule, false, false>(b, c);
}

}  // namespace

TRIBO_VECTOR_CLONES void pair_charges(PairBatch &b, const BatchCharging &c) {
  switch (c.law.rule) {
    case TransferRule::Growing: batch_charges<TransferRule::Growing>(b, c); break;
    case TransferRule::NewArea: batch_charges<TransferRule::NewArea>(b, c); break;
    case TransferRule::Reversible: batch_charges<TransferRule::Reversible>(b, c); break;
  }
}

// Compiled also for wider vectors, taken where the processor has them. The
// results are the same bits: the build contracts no multiply-adds
// (-ffp-contract=off), and every operation here is correctly rounded.
// One for each law of the table (laws/registry.hpp): a law without one does not link.
TRIBO_VECTOR_CLONES void HertzMindlin::batch(PairBatch &b, double dt) {
  batch_law<HertzMindlin>(b, dt);
}

TRIBO_VECTOR_CLONES void LinearSpringDashpot::batch(PairBatch &b, double dt) {
  batch_law<LinearSpringDashpot>(b, dt);
}

}  // namespace tribo
