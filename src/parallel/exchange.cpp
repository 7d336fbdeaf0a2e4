#include "parallel/exchange.hpp"

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "core/error.hpp"

namespace tribo {
namespace {

template <typename T>
void put(std::vector<unsigned char> &out, const T &v) {
  const auto *b = reinterpret_cast<const unsigned char *>(&v);
  out.insert(out.end(), b, b + sizeof(T));
}

template <typename T>
T take(const std::vector<unsigned char> &in, std::size_t &at) {
  if (at + sizeof(T) > in.size()) throw Error("bug: a message between ranks is shorter than its contents");
  T v;
  std::memcpy(&v, in.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

// The state that changes every step: what a ghost needs refreshed.
struct Moving {
  Vec3 x, v, w;
  double charge;
};

}  // namespace

void pack_particles(const Particles &p, const std::vector<std::size_t> &which, std::vector<unsigned char> &out) {
  put<std::uint64_t>(out, which.size());
  p.for_each_field([&](const auto &a) {
    for (std::size_t i : which) put(out, a[i]);
  });
}

std::size_t unpack_particles(const std::vector<unsigned char> &in, std::size_t at, Particles &p) {
  const auto n = static_cast<std::size_t>(take<std::uint64_t>(in, at));
  const std::size_t first = p.size();
  p.resize(first + n);
  p.for_each_field([&](auto &a) {
    using T = typename std::decay_t<decltype(a)>::value_type;
    for (std::size_t k = 0; k < n; ++k) a[first + k] = take<T>(in, at);
  });
  return at;
}

void ParticleExchange::migrate(const Comm &comm, const Decomposition &d, Particles &p, std::size_t n_owned,
                               std::vector<WallSlot> &slots, std::size_t walls, std::vector<PairContact> &contacts) {
  p.resize(n_owned);  // the ghosts go
  n_owned_ = n_owned;
  n_ghosts_ = 0;
  sent_ = 0;
  const std::size_t n = p.size();
  if (!comm.parallel()) return;
  const auto ranks = static_cast<std::size_t>(comm.size());
  const int me = comm.rank();
  std::vector<std::vector<std::size_t>> leaving(ranks);
  std::vector<std::size_t> staying;
  std::unordered_map<std::int64_t, int> destination;
  for (std::size_t i = 0; i < n; ++i) {
    const int r = d.owner(p.x_listed[i]);
    if (r == me) {
      staying.push_back(i);
    } else {
      leaving[static_cast<std::size_t>(r)].push_back(i);
      destination[p.id[i]] = r;
    }
  }
  sent_ = n - staying.size();
  std::vector<std::vector<unsigned char>> send(ranks);
  std::vector<std::vector<PairContact>> send_contacts(ranks);
  // a contact lives with its lower-id member, whose rank computes it
  std::vector<PairContact> kept;
  for (const PairContact &c : contacts) {
    const auto a = destination.find(c.a);
    if (a != destination.end()) send_contacts[static_cast<std::size_t>(a->second)].push_back(c);
    else kept.push_back(c);
  }
  contacts = std::move(kept);
  for (std::size_t r = 0; r < ranks; ++r) {
    if (leaving[r].empty() && send_contacts[r].empty()) continue;
    pack_particles(p, leaving[r], send[r]);
    for (std::size_t i : leaving[r])
      for (std::size_t w = 0; w < walls; ++w) put(send[r], slots[i * walls + w]);
    put<std::uint64_t>(send[r], send_contacts[r].size());
    for (const PairContact &c : send_contacts[r]) put(send[r], c);
  }
  const auto received = comm.all_to_all(send);
  // keep the staying ones in order, then append the arrivals by rank
  std::vector<unsigned char> mine;
  pack_particles(p, staying, mine);
  std::vector<WallSlot> kept_slots;
  kept_slots.reserve(staying.size() * walls);
  for (std::size_t i : staying)
    for (std::size_t w = 0; w < walls; ++w) kept_slots.push_back(slots[i * walls + w]);
  slots = std::move(kept_slots);
  p = Particles{};
  unpack_particles(mine, 0, p);
  for (std::size_t r = 0; r < ranks; ++r) {
    if (static_cast<int>(r) == me || received[r].empty()) continue;
    const auto &in = received[r];
    const std::size_t before = p.size();
    std::size_t at = unpack_particles(in, 0, p);
    for (std::size_t k = 0; k < (p.size() - before) * walls; ++k) slots.push_back(take<WallSlot>(in, at));
    const auto nc = take<std::uint64_t>(in, at);
    for (std::uint64_t k = 0; k < nc; ++k) contacts.push_back(take<PairContact>(in, at));
  }
  sort_contacts(contacts);
  n_owned_ = p.size();
}

void ParticleExchange::make_ghosts(const Comm &comm, const Decomposition &d, const Domain &domain, Particles &p,
                                   double reach) {
  n_owned_ = p.size();
  n_ghosts_ = 0;
  const auto ranks = static_cast<std::size_t>(comm.size());
  send_.assign(ranks, {});
  recv_count_.assign(ranks, 0);
  if (!comm.parallel()) return;
  const int me = comm.rank();
  for (std::size_t i = 0; i < n_owned_; ++i)
    for (int r = 0; r < comm.size(); ++r)
      if (r != me && d.distance(p.x_listed[i], r, domain) < reach) send_[static_cast<std::size_t>(r)].push_back(i);
  std::vector<std::vector<unsigned char>> send(ranks);
  for (std::size_t r = 0; r < ranks; ++r)
    if (!send_[r].empty()) pack_particles(p, send_[r], send[r]);
  const auto received = comm.all_to_all(send);
  for (std::size_t r = 0; r < ranks; ++r) {
    if (received[r].empty()) continue;
    const std::size_t before = p.size();
    unpack_particles(received[r], 0, p);
    recv_count_[r] = p.size() - before;
  }
  n_ghosts_ = p.size() - n_owned_;
}

void ParticleExchange::update_ghosts(const Comm &comm, Particles &p) {
  if (!comm.parallel()) return;
  // only the ranks whose regions touch: the ones this rank sends ghosts to and receives them from
  const auto ranks = static_cast<std::size_t>(comm.size());
  to_.clear();
  from_.clear();
  sends_.resize(ranks);
  recvs_.resize(ranks);
  std::size_t ns = 0, nr = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    if (!send_[r].empty()) {
      to_.push_back(static_cast<int>(r));
      auto &out = sends_[ns++];
      out.clear();
      out.reserve(send_[r].size() * sizeof(Moving));
      for (std::size_t i : send_[r]) put(out, Moving{p.x[i], p.v[i], p.w[i], p.charge[i]});
    }
    if (recv_count_[r] > 0) {
      from_.push_back(static_cast<int>(r));
      recvs_[nr++].resize(recv_count_[r] * sizeof(Moving));
    }
  }
  sends_.resize(ns);
  recvs_.resize(nr);
  comm.exchange(to_, sends_, from_, recvs_);
  std::size_t g = n_owned_;
  for (const auto &in : recvs_) {  // by rank, as make_ghosts appended them
    std::size_t at = 0;
    while (at < in.size()) {
      const Moving m = take<Moving>(in, at);
      p.x[g] = m.x;
      p.v[g] = m.v;
      p.w[g] = m.w;
      p.charge[g] = m.charge;
      ++g;
    }
  }
}

void ParticleExchange::index_shared_pairs(const NeighborList &list, const Particles &p) {
  const std::size_t ranks = recv_count_.size();
  pairs_out_.assign(ranks, {});
  pairs_in_.assign(ranks, {});
  if (n_ghosts_ == 0) return;
  // the rank each ghost came from: they were appended by rank
  std::vector<std::size_t> first(ranks + 1, n_owned_);
  for (std::size_t r = 0; r < ranks; ++r) first[r + 1] = first[r] + recv_count_[r];
  auto rank_of = [&](std::size_t g) {
    return static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), g) - first.begin()) - 1;
  };
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const auto i = static_cast<std::size_t>(list.owner_[k]), j = static_cast<std::size_t>(list.partner_[k]);
    if (i < n_owned_ && j >= n_owned_) pairs_out_[rank_of(j)].push_back(k);
    else if (i >= n_owned_) pairs_in_[rank_of(i)].push_back(k);
  }
  auto by_ids = [&](std::size_t x, std::size_t y) {
    const std::int64_t ax = p.id[static_cast<std::size_t>(list.owner_[x])], ay = p.id[static_cast<std::size_t>(list.owner_[y])];
    return ax < ay || (ax == ay && p.id[static_cast<std::size_t>(list.partner_[x])] < p.id[static_cast<std::size_t>(list.partner_[y])]);
  };
  for (std::size_t r = 0; r < ranks; ++r) {
    std::sort(pairs_out_[r].begin(), pairs_out_[r].end(), by_ids);
    std::sort(pairs_in_[r].begin(), pairs_in_[r].end(), by_ids);
  }
}

void ParticleExchange::exchange_pair_results(const Comm &comm, std::vector<PairResult> &results) {
  const std::size_t ranks = pairs_out_.size();
  pair_to_.clear();
  pair_from_.clear();
  pair_sends_.resize(ranks);
  pair_recvs_.resize(ranks);
  std::size_t ns = 0, nr = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    if (!pairs_out_[r].empty()) {
      pair_to_.push_back(static_cast<int>(r));
      auto &out = pair_sends_[ns++];
      out.clear();
      out.reserve(pairs_out_[r].size() * sizeof(PairResult));
      for (std::size_t k : pairs_out_[r]) put(out, results[k]);
    }
    if (!pairs_in_[r].empty()) {
      pair_from_.push_back(static_cast<int>(r));
      pair_recvs_[nr++].resize(pairs_in_[r].size() * sizeof(PairResult));
    }
  }
  pair_sends_.resize(ns);
  pair_recvs_.resize(nr);
  comm.exchange(pair_to_, pair_sends_, pair_from_, pair_recvs_);
  for (std::size_t m = 0; m < pair_from_.size(); ++m) {
    const auto &list = pairs_in_[static_cast<std::size_t>(pair_from_[m])];
    std::size_t at = 0;
    for (std::size_t k : list) results[k] = take<PairResult>(pair_recvs_[m], at);
  }
}

}  // namespace tribo
