// The state of a Simulation as a whole: gathered on the root for the outputs, saved
// into a checkpoint, and taken up from one.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "run/simulation.hpp"
#include "run/simulation_parts.hpp"

namespace tribo {

void sort_by_id(Particles &p, std::vector<WallSlot> *slots, std::size_t walls) {
  if (std::is_sorted(p.id.begin(), p.id.end())) return;
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  p.for_each_field([&](auto &a) {
    auto copy = a;
    for (std::size_t k = 0; k < order.size(); ++k) a[k] = copy[order[k]];
  });
  if (!slots) return;
  const auto copy = *slots;
  for (std::size_t k = 0; k < order.size(); ++k)
    for (std::size_t w = 0; w < walls; ++w) (*slots)[k * walls + w] = copy[order[k] * walls + w];
}

Simulation::Simulation(Scenario sc, ByteReader &r) : sc_(std::move(sc)) {
  time_ = r.value<double>();
  steps_ = r.value<std::int64_t>();
  balanced_at_ = r.value<std::int64_t>();
  field_energy_ = r.value<double>();
  initial_charge_ = r.value<double>();
  const Vec3 field_frame = r.value<Vec3>();
  const auto n = r.value<std::uint64_t>();
  p_.for_each_field([&](auto &a) { r.vector(a); });
  bool ok = true;
  p_.for_each_field([&](auto &a) { ok = ok && a.size() == n; });
  for (std::size_t i = 0; ok && i < p_.size(); ++i)
    ok = p_.species[i] >= 0 && static_cast<std::size_t>(p_.species[i]) < sc_.species.size() && p_.material[i] >= 0 &&
         static_cast<std::size_t>(p_.material[i]) < sc_.materials.size() && p_.radius[i] > 0 && p_.radius[i] <= 1 &&
         p_.mass[i] > 0 && std::isfinite(p_.mass[i]) &&
         std::isfinite(p_.charge[i]) && std::isfinite(p_.work_function[i]) && std::isfinite(p_.charge_sent_to_ground[i]) &&
         std::isfinite(p_.x_listed[i].x + p_.x_listed[i].y + p_.x_listed[i].z) && (i == 0 || p_.id[i - 1] < p_.id[i]);
  ok = ok && std::isfinite(field_frame.x + field_frame.y + field_frame.z);
  ok = ok && std::isfinite(time_) && steps_ >= 0 && balanced_at_ >= 0 && balanced_at_ <= steps_ && std::isfinite(initial_charge_);
  if (!ok) throw Error("the checkpoint's particles are inconsistent with its scenario (damaged file)");
  const auto builds = r.value<std::int64_t>();
  std::vector<PairContact> contacts;
  r.vector(contacts);
  for (std::size_t k = 0; ok && k < contacts.size(); ++k)
    ok = contacts[k].a < contacts[k].b && contacts[k].h.plausible() &&
         (k == 0 || contacts[k - 1].a < contacts[k].a || (contacts[k - 1].a == contacts[k].a && contacts[k - 1].b < contacts[k].b));
  std::vector<WallSlot> slots;
  r.vector(slots);
  ok = ok && builds >= 0 && slots.size() == n * make_walls(sc_).size();
  for (std::size_t k = 0; ok && k < slots.size(); ++k)
    ok = slots[k].h.plausible() && std::isfinite(slots[k].charge) &&
         std::isfinite(slots[k].force.x + slots[k].force.y + slots[k].force.z);
  if (!ok) throw Error("the checkpoint's contacts are inconsistent (damaged file)");
  CollisionCounts counts;
  r.vector(counts.started);
  r.vector(counts.ended);
  r.vector(counts.peak_area_sum);
  flow_ = Flow(sc_);
  flow_.load(r, make_walls(sc_).size());
  list_.set_builds(builds);
  init(false, std::move(slots), std::move(contacts));
  refresh_.set_frame(field_frame);
  // the counts live on one rank, so that their sum over the ranks is the checkpoint's
  if (comm_.root()) contacts_.set_collisions(counts);
}

RunState Simulation::gather() const {
  if (ahead_) throw Error("bug: the state was read between a step and the one it promised to follow");
  RunState st;
  const std::size_t nw = walls_.size();
  // this rank's owned particles, packed, then gathered on the root
  std::vector<std::size_t> mine(n_owned_);
  for (std::size_t i = 0; i < n_owned_; ++i) mine[i] = i;
  std::vector<unsigned char> bytes;
  pack_particles(p_, mine, bytes);
  std::vector<WallSlot> own_slots = contacts_.wall_slots();
  const auto slot_bytes = reinterpret_cast<const unsigned char *>(own_slots.data());
  bytes.insert(bytes.end(), slot_bytes, slot_bytes + own_slots.size() * sizeof(WallSlot));
  std::vector<std::int64_t> counts = contacts_.collisions().started;
  counts.insert(counts.end(), contacts_.collisions().ended.begin(), contacts_.collisions().ended.end());
  counts.insert(counts.end(), contacts_.collisions().peak_area_sum.begin(), contacts_.collisions().peak_area_sum.end());
  std::int64_t in_contact = 0;
  in_contact += contacts_.pair_contacts().touching(list_, n_owned_);
  counts.push_back(in_contact);
  comm_.sum(counts);
  if (!comm_.parallel()) {
    st.particles = p_;
    st.wall_slots = std::move(own_slots);
  } else {
    // one message per rank: [particles][their wall slots]; a length prefix keeps them apart
    std::vector<unsigned char> framed;
    const std::uint64_t len = bytes.size();
    framed.resize(sizeof len);
    std::memcpy(framed.data(), &len, sizeof len);
    framed.insert(framed.end(), bytes.begin(), bytes.end());
    const auto all = comm_.gather(framed);
    std::size_t at = 0;
    while (at < all.size()) {
      std::uint64_t l = 0;
      std::memcpy(&l, all.data() + at, sizeof l);
      at += sizeof l;
      const std::vector<unsigned char> piece(all.begin() + static_cast<std::ptrdiff_t>(at),
                                             all.begin() + static_cast<std::ptrdiff_t>(at + l));
      const std::size_t before = st.particles.size();
      const std::size_t end = unpack_particles(piece, 0, st.particles);
      const std::size_t ns = (st.particles.size() - before) * nw;
      const std::size_t first = st.wall_slots.size();
      st.wall_slots.resize(first + ns);
      if (ns) std::memcpy(st.wall_slots.data() + first, piece.data() + end, ns * sizeof(WallSlot));
      at += l;
    }
    sort_by_id(st.particles, &st.wall_slots, nw);  // as one rank holds them
  }
  const std::size_t types = contacts_.collisions().started.size();
  st.collisions.resize(contacts_.collisions().n_species, contacts_.collisions().n_walls);
  for (std::size_t k = 0; k < types; ++k) {
    st.collisions.started[k] = counts[k];
    st.collisions.ended[k] = counts[types + k];
    st.collisions.peak_area_sum[k] = counts[2 * types + k];
  }
  st.contacts_particle = counts.back();
  return st;
}

void Simulation::save(ByteWriter &w) const {
  if (ahead_) throw Error("bug: a checkpoint was asked between a step and the one it promised to follow");
  // one process holds its particles in id order already: no gathered copy of them
  const bool alone = !comm_.parallel();
  const RunState st = alone ? RunState{} : gather();
  const Particles &particles = alone ? p_ : st.particles;
  const std::vector<WallSlot> slots = alone ? contacts_.wall_slots() : st.wall_slots;
  const CollisionCounts &collisions = alone ? contacts_.collisions() : st.collisions;
  // every rank's contacts, one entry per pair, by (a, b). One process's list is
  // in that order already (rows in id order, each by partner id): streamed from it.
  std::uint64_t listed = 0;
  bool in_order = alone;
  std::pair<std::int64_t, std::int64_t> last{-1, -1};
  if (alone)
    contacts_.pair_contacts().for_each_contact(list_, p_, n_owned_, [&](const PairContact &c) {
      in_order = in_order && std::pair{c.a, c.b} > last;
      last = {c.a, c.b};
      ++listed;
    });
  std::vector<PairContact> contacts;
  if (!in_order) {
    contacts = comm_.gather(contacts_.pair_contacts().contacts(list_, p_, n_owned_));
    sort_contacts(contacts);
  }
  if (!comm_.root()) return;
  const std::size_t n = alone ? n_owned_ : particles.size();
  particles.for_each_field([&](const auto &a) {
    if (a.size() < n) throw Error("bug: a particle array is shorter than the particles");
  });
  w.value(time_);
  w.value(steps_);
  w.value(balanced_at_);
  w.value(field_energy_);
  w.value(initial_charge_);
  w.value(refresh_.frame());
  w.value<std::uint64_t>(n);
  particles.for_each_field([&](const auto &a) { w.vector_prefix(a, n); });
  w.value(list_.builds());
  if (in_order) {
    w.value(listed);  // as vector() writes them
    contacts_.pair_contacts().for_each_contact(list_, p_, n_owned_, [&](const PairContact &c) { w.value(c); });
  } else {
    w.vector(contacts);
  }
  w.vector(slots);
  w.vector(collisions.started);
  w.vector(collisions.ended);
  w.vector(collisions.peak_area_sum);
  flow_.save(w);
}

namespace {

// Why the state cannot be set now, or what is wrong with value i (labels name it).
void check_settable(const Simulation &sim, const char *what) {
  if (sim.comm().parallel()) throw Error(fmt::format("the {} are set in one process only, not under MPI", what));
  if (sim.ahead()) throw Error(fmt::format("bug: the {} are set between the halves of a step", what));
}

void check_finite(bool finite, const Particles &p, std::size_t i, const char *what) {
  if (!finite) throw Error(fmt::format("the {} of particle {} is not finite", what, p.label[i]));
}

}  // namespace

void Simulation::set_charges(const double *q) {
  check_settable(*this, "charges");
  for (std::size_t i = 0; i < n_owned_; ++i) check_finite(std::isfinite(q[i]), p_, i, "charge");
  double added = 0;
  for (std::size_t i = 0; i < n_owned_; ++i) {
    added += q[i] - p_.charge[i];
    p_.charge[i] = q[i];
  }
  initial_charge_ += added;
}

void Simulation::set_velocities(const Vec3 *v) {
  check_settable(*this, "velocities");
  for (std::size_t i = 0; i < n_owned_; ++i)
    check_finite(std::isfinite(v[i].x) && std::isfinite(v[i].y) && std::isfinite(v[i].z), p_, i, "velocity");
  std::copy(v, v + n_owned_, p_.v.begin());
}

}  // namespace tribo
