// The physics of one block's pairs, with no scheduling in it: which pairs touch,
// the contacts that ended (counted, and under the reversible rule their charge
// given back), and the contact law with charging on the touching ones in batches
// (PairBatch). Each particle's own sums go to the block's arrays; what a pair gives
// its partner goes where the schedule's ShareRoute says.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "charging/charging_law.hpp"
#include "charging/contact_field.hpp"
#include "contact/collision_counts.hpp"
#include "contact/contact_step.hpp"
#include "contact/pair_batch.hpp"
#include "contact/pair_material.hpp"
#include "core/domain.hpp"
#include "neighbor/neighbor_list.hpp"
#include "particles/particles.hpp"
#include "schedule/block_schedule.hpp"

namespace tribo {

// The kernels' steps are inlined into the pass's loop over a thread's blocks, as one function: its
// locals then stay in registers across the steps, where calls would reload them from memory.
#define TRIBO_KERNEL [[gnu::always_inline]] inline

template <typename Law, bool Charging>
class PairKernel {
 public:
  // `batch`: this thread's
  PairKernel(const ContactStep &s, PairBatch &batch) : s_(s), image_(s.image), batch_(batch) {
    const PairTable &table = *s.table;
    batch_.uniform = table.n == 1 ? &table.pairs[0] : nullptr;
    batch_.area_model = s.law.area;
  }

  // The block's pairs: the owners' sums into `own`, the partners' through `route`. `touching`: this
  // thread's scratch, two entries a pair of the block.
  TRIBO_KERNEL void block(const ClaimedBlock &blk, const ShareRoute &route, BlockSums &own, std::vector<std::int64_t> &touching,
             CollisionCounts &counts, ContactTally &tally) {
    const NeighborList &list = *s_.list;
    const std::int64_t k0 = list.first()[static_cast<std::size_t>(blk.b0)], k1 = list.first()[static_cast<std::size_t>(blk.b1)];
    if (touching.size() < 2 * static_cast<std::size_t>(k1 - k0)) touching.resize(2 * static_cast<std::size_t>(k1 - k0));
    std::int64_t *pending = touching.data(), *ended = pending + (k1 - k0);
    std::int64_t n_touching = 0, n_ended = 0;
    sweep(blk, route, k0, k1, pending, n_touching, ended, n_ended);
    end_contacts(blk, route, ended, n_ended, own, counts);
    for (std::int64_t c0 = 0; c0 < n_touching; c0 += PairBatch::kSize)
      contacts(blk, route, pending + c0, std::min<std::int64_t>(PairBatch::kSize, n_touching - c0), own, counts, tally);
  }

 private:
  // Which of the block's pairs touch, and which stopped touching this step: both listed without a
  // branch (a pair near contact is a coin toss for the branch predictor), so that the law's loop runs
  // over contacts only and the sweep stays short, in registers. A block that serves every partner
  // (most do) has no share to clear: its loop has no test for it.
  TRIBO_KERNEL void sweep(const ClaimedBlock &blk, const ShareRoute &route, std::int64_t k0, std::int64_t k1,
                          std::int64_t *pending, std::int64_t &m, std::int64_t *ended, std::int64_t &n_ended) const {
    if (route.block_served) sweep_pairs<false>(blk, route, k0, k1, pending, m, ended, n_ended);
    else sweep_pairs<true>(blk, route, k0, k1, pending, m, ended, n_ended);
  }

  template <bool ClearShares>
  TRIBO_KERNEL void sweep_pairs(const ClaimedBlock &blk, const ShareRoute &shared_route, std::int64_t k0,
                                std::int64_t k1, std::int64_t *pending, std::int64_t &m_out, std::int64_t *ended,
                                std::int64_t &ended_out) const {
    // copies of what the loop reads at every pair (the route too): reached through a pointer, they could
    // as far as the compiler knows be changed by any store, and would be loaded again after each
    const ShareRoute route = shared_route;
    const MinimumImage image = image_;
    const Vec3 *x = s_.p->x.data();
    const double *radius = s_.p->radius.data();
    const std::uint8_t *owner_low = s_.list->owner_low().data();
    const int *partner = s_.list->partner().data();
    const ContactHistory *history = s_.history;
    const OwnerInBlock owner_of(blk.b0);
    std::int64_t m = 0, n_ended = 0;
    for (std::int64_t kk = k0; kk < k1; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      const std::size_t i = owner_of(owner_low[k]), j = static_cast<std::size_t>(partner[k]);
      const Vec3 d = image(x[i] - x[j]);
      const double r2 = norm2(d), rsum = radius[i] + radius[j];
      const bool touches = r2 < rsum * rsum;
      pending[m] = kk;
      m += touches;
      ended[n_ended] = kk;
      n_ended += (history[k].area > 0) > touches;  // had an area and does not touch
      // the others give their partners nothing (always, under MPI: the exchange fills some of them;
      // the contacts overwrite the touching)
      if constexpr (ClearShares) route.clear_unserved<Charging>(j, k);
    }
    m_out = m;
    ended_out = n_ended;
  }

  // The contacts that ended, in list order (as the sums take them): counted, history cleared, and
  // under the reversible rule the area's charge given back.
  TRIBO_KERNEL void end_contacts(const ClaimedBlock &blk, const ShareRoute &shared_route, const std::int64_t *ended,
                    std::int64_t n_ended, BlockSums &own, CollisionCounts &counts) const {
    const ShareRoute route = shared_route;
    const Particles &p = *s_.p;
    const OwnerInBlock owner_of(blk.b0);
    for (std::int64_t e = 0; e < n_ended; ++e) {
      const std::size_t k = static_cast<std::size_t>(ended[e]);
      const std::size_t i = owner_of(s_.list->owner_low()[k]), j = static_cast<std::size_t>(s_.list->partner()[k]);
      ContactHistory &h = s_.history[k];
      const int type = counts.pair_type(p.species[i], p.species[j]);
      ++counts.ended[static_cast<std::size_t>(type)];
      counts.peak_area_sum[static_cast<std::size_t>(type)] += area_units(h.area_peak);
      if constexpr (Charging) {
        if (s_.law.rule == TransferRule::Reversible) {  // the area shrinks to zero: give back
          const Vec3 d = image_(p.x[i] - p.x[j]);
          const Vec3 nrm = d * (1.0 / std::sqrt(norm2(d)));
          const double e_n = s_.fields.pair_normal(i, j, d, nrm, p.radius[i], p.radius[j]);
          const double dq_pair = s_.law.exchanged(-h.area, p.work_function[i], p.work_function[j], e_n);
          own.dq[static_cast<std::int64_t>(i) - blk.b0] += dq_pair;
          route.give_charge(j, k, -dq_pair);
        }
      }
      h = ContactHistory{};  // (a pair never in contact keeps its zero history untouched)
    }
  }

  // One batch of touching pairs, in list order (each particle's sum runs over its partners in id
  // order): gathered, the law on all of them at once, then applied.
  TRIBO_KERNEL void contacts(const ClaimedBlock &blk, const ShareRoute &route, const std::int64_t *pending, std::int64_t count,
                BlockSums &own, CollisionCounts &counts, ContactTally &tally) {
    gather(blk, pending, count);
    pair_forces<Law>(batch_, s_.dt);
    if constexpr (Charging) {
      if (s_.fields.efield) others_fields(blk, pending);
      pair_charges(batch_, BatchCharging{s_.law, s_.fields.e_uniform, s_.fields.e_local != nullptr, s_.fields.efield != nullptr});
    }
    apply(blk, route, pending, own, counts, tally);
  }

  TRIBO_KERNEL void gather(const ClaimedBlock &blk, const std::int64_t *pending, std::int64_t count) {
    const Particles &p = *s_.p;
    const std::uint8_t *owner_low = s_.list->owner_low().data();
    const int *partner = s_.list->partner().data();
    const OwnerInBlock owner_of(blk.b0);
    PairBatch &batch = batch_;
    batch.n = static_cast<int>(count);
    for (int q = 0; q < batch.n; ++q) {
      const std::size_t k = static_cast<std::size_t>(pending[q]);
      const std::size_t i = owner_of(owner_low[k]), j = static_cast<std::size_t>(partner[k]);
      const Vec3 d = image_(p.x[i] - p.x[j]);
      const Vec3 v = p.v[i] - p.v[j], &wi = p.w[i], &wj = p.w[j], &xi = s_.history[k].xi;
      batch.dx[q] = d.x, batch.dy[q] = d.y, batch.dz[q] = d.z;
      batch.ri[q] = p.radius[i], batch.rj[q] = p.radius[j], batch.mi[q] = p.mass[i], batch.mj[q] = p.mass[j];
      batch.vx[q] = v.x, batch.vy[q] = v.y, batch.vz[q] = v.z;
      batch.wix[q] = wi.x, batch.wiy[q] = wi.y, batch.wiz[q] = wi.z;
      batch.wjx[q] = wj.x, batch.wjy[q] = wj.y, batch.wjz[q] = wj.z;
      batch.xix[q] = xi.x, batch.xiy[q] = xi.y, batch.xiz[q] = xi.z;
      if (!batch.uniform) batch.set_material(q, (*s_.table)(p.material[i], p.material[j]));
      if constexpr (Charging) gather_charging(q, i, j, k);
    }
  }

  TRIBO_KERNEL void gather_charging(int q, std::size_t i, std::size_t j, std::size_t k) {
    const Particles &p = *s_.p;
    PairBatch &batch = batch_;
    batch.qi[q] = p.charge[i], batch.qj[q] = p.charge[j];
    batch.vi[q] = p.work_function[i], batch.vj[q] = p.work_function[j];
    batch.area_before[q] = s_.history[k].area, batch.area_peak[q] = s_.history[k].area_peak;
    if (s_.fields.e_local) {
      const Vec3 e = s_.fields.external_at_pair(i, j);
      batch.ex[q] = e.x, batch.ey[q] = e.y, batch.ez[q] = e.z;
    }
  }

  // The others' field at each contact of the batch (its area known): only where the contact
  // exchanges charge. Under the growing and new-area rules a contact whose area did not grow
  // exchanges none whatever the field (a zero times it), so its field is left at zero.
  TRIBO_KERNEL void others_fields(const ClaimedBlock &blk, const std::int64_t *pending) {
    const Particles &p = *s_.p;
    PairBatch &batch = batch_;
    const OwnerInBlock owner_of(blk.b0);
    const TransferRule rule = s_.law.rule;
    for (int q = 0; q < batch.n; ++q) {
      const double since = rule == TransferRule::NewArea ? batch.area_peak[q] : batch.area_before[q];
      if (rule != TransferRule::Reversible && !(batch.area[q] > since)) {
        batch.pex[q] = batch.pey[q] = batch.pez[q] = 0;
        continue;
      }
      const std::size_t k = static_cast<std::size_t>(pending[q]);
      const std::size_t i = owner_of(s_.list->owner_low()[k]), j = static_cast<std::size_t>(s_.list->partner()[k]);
      const Vec3 d{batch.dx[q], batch.dy[q], batch.dz[q]};
      const double li = p.radius[i] - 0.5 * (p.radius[i] + p.radius[j] - std::sqrt(norm2(d)));
      const Vec3 e = s_.fields.others_at_pair(i, j, d, li);
      batch.pex[q] = e.x, batch.pey[q] = e.y, batch.pez[q] = e.z;
    }
  }

  TRIBO_KERNEL void apply(const ClaimedBlock &blk, const ShareRoute &shared_route, const std::int64_t *pending, BlockSums &own,
             CollisionCounts &counts, ContactTally &tally) {
    const ShareRoute route = shared_route;
    const Particles &p = *s_.p;
    const PairBatch &batch = batch_;
    const OwnerInBlock owner_of(blk.b0);
    double batch_worst = 0;
    for (int q = 0; q < batch.n; ++q) {
      const std::size_t k = static_cast<std::size_t>(pending[q]);
      const std::size_t i = owner_of(s_.list->owner_low()[k]), j = static_cast<std::size_t>(s_.list->partner()[k]);
      const std::int64_t local = static_cast<std::int64_t>(i) - blk.b0;
      ContactHistory &h = s_.history[k];
      h.xi = Vec3{batch.xix[q], batch.xiy[q], batch.xiz[q]};
      const Vec3 f{batch.fx[q], batch.fy[q], batch.fz[q]};
      const double area = batch.area[q];
      if (h.area == 0) ++counts.started[static_cast<std::size_t>(counts.pair_type(p.species[i], p.species[j]))];
      // (computed whether or not the contact grew: no growth gives no charge, and a resting bed
      // grows and shrinks at random, where a branch mispredicted)
      const double dq_pair = Charging ? batch.dq[q] : 0.0;
      h.area = area;
      h.area_peak = std::max(h.area_peak, area);
      own.f[local] += f;
      own.t[local] += Vec3{batch.tix[q], batch.tiy[q], batch.tiz[q]};
      own.dq[local] += dq_pair;
      route.give<Charging>(j, k, -f, Vec3{batch.tjx[q], batch.tjy[q], batch.tjz[q]}, -dq_pair);
      batch_worst = std::max(batch_worst, batch.overlap_ratio[q]);
    }
    if (batch_worst >= tally.worst)  // (rarely, once a step is under way)
      for (int q = 0; q < batch.n; ++q) {
        const std::size_t i = owner_of(s_.list->owner_low()[static_cast<std::size_t>(pending[q])]);
        tally.keep_worst(batch.overlap_ratio[q], static_cast<std::int64_t>(i));
      }
  }

  const ContactStep &s_;
  const MinimumImage image_;
  PairBatch &batch_;
};

}  // namespace tribo
