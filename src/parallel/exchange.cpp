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

namespace {

// Point to point with the ranks this one has items for (out[r] not empty) and
// those it expects items from (in_count[r] > 0): item i of out[r] goes as pack(i),
// a T; what comes from rank r is handed in order to unpack(r, j, value).
template <typename T, typename Pack, typename Unpack>
void exchange_items(const Comm &comm, Messages &m, const std::vector<std::vector<std::size_t>> &out,
                    const std::vector<std::size_t> &in_count, Pack &&pack, Unpack &&unpack) {
  const std::size_t ranks = out.size();
  m.to.clear();
  m.from.clear();
  m.sends.resize(ranks);
  m.recvs.resize(ranks);
  std::size_t ns = 0, nr = 0;
  for (std::size_t r = 0; r < ranks; ++r) {
    if (!out[r].empty()) {
      m.to.push_back(static_cast<int>(r));
      auto &bytes = m.sends[ns++];
      bytes.clear();
      bytes.reserve(out[r].size() * sizeof(T));
      for (std::size_t i : out[r]) put(bytes, pack(i));
    }
    if (in_count[r] > 0) {
      m.from.push_back(static_cast<int>(r));
      m.recvs[nr++].resize(in_count[r] * sizeof(T));
    }
  }
  m.sends.resize(ns);
  m.recvs.resize(nr);
  comm.exchange(m.to, m.sends, m.from, m.recvs);
  for (std::size_t k = 0; k < nr; ++k) {
    std::size_t at = 0;
    for (std::size_t j = 0; at < m.recvs[k].size(); ++j)
      unpack(static_cast<std::size_t>(m.from[k]), j, take<T>(m.recvs[k], at));
  }
}

}  // namespace

void ParticleExchange::update_ghosts(const Comm &comm, Particles &p) {
  if (!comm.parallel()) return;
  // only the ranks whose regions touch; the ghosts came in rank order
  std::size_t g = n_owned_;
  exchange_items<Moving>(
      comm, ghost_messages_, send_, recv_count_, [&](std::size_t i) { return Moving{p.x[i], p.v[i], p.w[i], p.charge[i]}; },
      [&](std::size_t, std::size_t, const Moving &m) {
        p.x[g] = m.x;
        p.v[g] = m.v;
        p.w[g] = m.w;
        p.charge[g] = m.charge;
        ++g;
      });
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
    const auto i = static_cast<std::size_t>(list.owner()[k]), j = static_cast<std::size_t>(list.partner()[k]);
    if (i < n_owned_ && j >= n_owned_) pairs_out_[rank_of(j)].push_back(k);
    else if (i >= n_owned_) pairs_in_[rank_of(i)].push_back(k);
  }
  auto by_ids = [&](std::size_t x, std::size_t y) {
    const std::int64_t ax = p.id[static_cast<std::size_t>(list.owner()[x])], ay = p.id[static_cast<std::size_t>(list.owner()[y])];
    return ax < ay || (ax == ay && p.id[static_cast<std::size_t>(list.partner()[x])] < p.id[static_cast<std::size_t>(list.partner()[y])]);
  };
  for (std::size_t r = 0; r < ranks; ++r) {
    std::sort(pairs_out_[r].begin(), pairs_out_[r].end(), by_ids);
    std::sort(pairs_in_[r].begin(), pairs_in_[r].end(), by_ids);
  }
}

void ParticleExchange::exchange_pair_shares(const Comm &comm, std::vector<PartnerShare> &shares,
                                             std::vector<double> *dq) {
  std::vector<std::size_t> in_count(pairs_in_.size());
  for (std::size_t r = 0; r < pairs_in_.size(); ++r) in_count[r] = pairs_in_[r].size();
  struct Shared {
    PartnerShare share;
    double dq;
  };
  exchange_items<Shared>(
      comm, pair_messages_, pairs_out_, in_count, [&](std::size_t k) { return Shared{shares[k], dq ? (*dq)[k] : 0.0}; },
      [&](std::size_t r, std::size_t j, const Shared &v) {
        const std::size_t k = pairs_in_[r][j];
        shares[k] = v.share;
        if (dq) (*dq)[k] = v.dq;
      });
}

}  // namespace tribo
