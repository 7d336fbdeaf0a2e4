#include "schedule/partner_shares.hpp"

#include <algorithm>

#include "core/parallel.hpp"
#include "core/vectors.hpp"

namespace tribo {

void PartnerShares::prepare(const NeighborList &list, bool charging, int threads) {
  const auto n = list.owned();
  if (share_.size() != list.pair_count()) resize_with_room(share_, list.pair_count());
  if (charging && share_dq_.size() != list.pair_count()) resize_with_room(share_dq_, list.pair_count());
  if (sum_.size() != n) sum_.assign(n, PartnerShare{});
  if (charging && sum_dq_.size() != n) sum_dq_.assign(n, 0.0);
  if (charging) own_dq_.resize(n);
  run_sums_.resize(static_cast<std::size_t>(threads));
  for (auto &r : run_sums_) {
    r.f.resize(kRun);
    r.t.resize(kRun);
    r.dq.resize(kRun);
  }
}

ShareRoute PartnerShares::route(const NeighborList &list, std::int64_t begin, std::int64_t end, bool fused,
                                bool block_served) {
  return ShareRoute{share_.data(),           sum_.data(), share_dq_.empty() ? nullptr : share_dq_.data(),
                    sum_dq_.empty() ? nullptr : sum_dq_.data(), list.lowest_source().data(), begin, end, fused,
                    block_served};
}

template <bool Charging>
void PartnerShares::add_run(Particles &p, const NeighborList &list, std::int64_t b0, std::int64_t b1, int thread,
                            ForceSink *sink) {
  RunSums &sums = run_sums_[static_cast<std::size_t>(thread)];
  Vec3 *f_acc = sums.f.data(), *t_acc = sums.t.data();
  double *dq_acc = sums.dq.data();
  for (std::int64_t m = 0; m < b1 - b0; ++m) {
    f_acc[m] = Vec3{};
    t_acc[m] = Vec3{};
    dq_acc[m] = 0;
  }
  // the block's transposed rows are one contiguous run, each row in its partners' id order; the
  // shares are read where the pair loop wrote them, in list order (scattered reads overlap, while
  // scattered writes would wait on each other)
  const std::int64_t s0 = list.by_partner_first()[static_cast<std::size_t>(b0)];
  const std::int64_t s1 = list.by_partner_first()[static_cast<std::size_t>(b1)];
  for (std::int64_t s = s0; s < s1; ++s) {
    const auto k = static_cast<std::size_t>(list.by_partner()[static_cast<std::size_t>(s)]);
    const std::int64_t local = list.by_partner_particle()[static_cast<std::size_t>(s)] - b0;
    f_acc[local] += share_[k].f;
    t_acc[local] += share_[k].t;
    if constexpr (Charging) dq_acc[local] += share_dq_[k];
  }
  for (std::int64_t jj = b0; jj < b1; ++jj) {
    const std::size_t j = static_cast<std::size_t>(jj);
    p.f[j] += f_acc[jj - b0];
    p.t[j] += t_acc[jj - b0];
    if constexpr (Charging) p.charge[j] += own_dq_[j] + dq_acc[jj - b0];
  }
  if (sink) sink->finished(b0, b1, p.f.data() + b0, p.t.data() + b0, true);
}

template <bool Charging>
void PartnerShares::add_all(Particles &p, const NeighborList &list, ForceSink *sink) {
  const std::int64_t n = static_cast<std::int64_t>(list.owned());
  for_each_range(n, [&](std::int64_t begin, std::int64_t end, int thread) {
    for (std::int64_t b0 = begin; b0 < end; b0 += kRun) add_run<Charging>(p, list, b0, std::min(end, b0 + kRun), thread, sink);
  });
}

template void PartnerShares::add_run<false>(Particles &, const NeighborList &, std::int64_t, std::int64_t, int, ForceSink *);
template void PartnerShares::add_run<true>(Particles &, const NeighborList &, std::int64_t, std::int64_t, int, ForceSink *);
template void PartnerShares::add_all<false>(Particles &, const NeighborList &, ForceSink *);
template void PartnerShares::add_all<true>(Particles &, const NeighborList &, ForceSink *);

}  // namespace tribo
