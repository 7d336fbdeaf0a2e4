#include "run/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <new>
#include <numbers>

#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "core/constants.hpp"
#include "core/parallel.hpp"
#include "integrate/verlet.hpp"
#include "field/conductors.hpp"
#include "field/image_order.hpp"
#include "field/mesh_solver.hpp"
#include "io/particles_csv.hpp"
#include "particles/initial_state.hpp"
#include "particles/numbering.hpp"
#include "particles/placement.hpp"

namespace tribo {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Puts the particles in id order (and their wall slots, `walls` per particle, with them).
void sort_by_id(Particles &p, std::vector<WallSlot> *slots = nullptr, std::size_t walls = 0) {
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

// Keeps items [b, e) of a, and frees the rest.
template <typename T>
void keep_only(std::vector<T> &a, std::size_t b, std::size_t e) {
  if (b == 0 && e == a.size()) return;
  a.erase(a.begin() + static_cast<std::ptrdiff_t>(e), a.end());
  a.erase(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(b));
  a.shrink_to_fit();
}
void keep_only(Particles &p, std::size_t b, std::size_t e) {
  p.for_each_field([&](auto &a) { keep_only(a, b, e); });
}

// This rank's block of particles [r N / P, (r + 1) N / P), before they go to their regions.
std::pair<std::size_t, std::size_t> block_of(const Comm &comm, std::size_t n) {
  const auto r = static_cast<std::size_t>(comm.rank()), P = static_cast<std::size_t>(comm.size());
  return {r * n / P, (r + 1) * n / P};
}

}  // namespace

Simulation::Simulation(Scenario sc) : sc_(std::move(sc)) {
  try {
    Rng rng(sc_.seed);
    if (sc_.from_csv.empty()) {
      p_ = place_particles(sc_, rng);
    } else {
      p_ = read_particles_csv(sc_, sc_.from_csv);
      number_by_slices(p_, sc_.container);
    }
    init(true, {}, {});
  } catch (const std::bad_alloc &) {
    // the estimate passed the limits the process can see, yet memory ran out
    const double n = !p_.empty() ? static_cast<double>(p_.size()) : expected_particles(sc_);
    throw Error(fmt::format("out of memory while setting up the particles: {} (the estimate is low for this "
                            "scenario, or other processes hold the memory)",
                            memory_need(n)),
                sc_.place_of(sc_.from_csv.empty() ? "species" : "placement.from_csv"));
  }
}

Simulation::Simulation(Scenario sc, Particles particles) : sc_(std::move(sc)), p_(std::move(particles)) {
  init(true, {}, {});
}

Simulation::Simulation(Scenario sc, ByteReader &r) : sc_(std::move(sc)) {
  time_ = r.value<double>();
  steps_ = r.value<std::int64_t>();
  balanced_at_ = r.value<std::int64_t>();
  field_energy_ = r.value<double>();
  initial_charge_ = r.value<double>();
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
  list_.set_builds(builds);
  init(false, std::move(slots), std::move(contacts));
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
  const auto slot_bytes = reinterpret_cast<const unsigned char *>(contacts_.wall_slots_.data());
  bytes.insert(bytes.end(), slot_bytes, slot_bytes + contacts_.wall_slots_.size() * sizeof(WallSlot));
  std::vector<std::int64_t> counts = contacts_.collisions().started;
  counts.insert(counts.end(), contacts_.collisions().ended.begin(), contacts_.collisions().ended.end());
  counts.insert(counts.end(), contacts_.collisions().peak_area_sum.begin(), contacts_.collisions().peak_area_sum.end());
  std::int64_t in_contact = 0;
  for (std::size_t k = 0; k < list_.history_.size(); ++k)
    in_contact += list_.history_[k].area > 0 && static_cast<std::size_t>(list_.owner_[k]) < n_owned_;
  counts.push_back(in_contact);
  comm_.sum(counts);
  if (!comm_.parallel()) {
    st.particles = p_;
    st.wall_slots = contacts_.wall_slots_;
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
  const std::vector<WallSlot> &slots = alone ? contacts_.wall_slots_ : st.wall_slots;
  const CollisionCounts &collisions = alone ? contacts_.collisions() : st.collisions;
  // every rank's contacts, one entry per pair, by (a, b). One process's list is
  // in that order already (rows in id order, each by partner id): streamed from it.
  std::uint64_t listed = 0;
  bool in_order = alone;
  std::pair<std::int64_t, std::int64_t> last{-1, -1};
  if (alone)
    list_.for_each_contact(p_, n_owned_, [&](const PairContact &c) {
      in_order = in_order && std::pair{c.a, c.b} > last;
      last = {c.a, c.b};
      ++listed;
    });
  std::vector<PairContact> contacts;
  if (!in_order) {
    contacts = comm_.gather(list_.contacts(p_, n_owned_));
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
  w.value<std::uint64_t>(n);
  particles.for_each_field([&](const auto &a) { w.vector_prefix(a, n); });
  w.value(list_.builds());
  if (in_order) {
    w.value(listed);  // as vector() writes them
    list_.for_each_contact(p_, n_owned_, [&](const PairContact &c) { w.value(c); });
  } else {
    w.vector(contacts);
  }
  w.vector(slots);
  w.vector(collisions.started);
  w.vector(collisions.ended);
  w.vector(collisions.peak_area_sum);
}

void Simulation::init(bool fresh, std::vector<WallSlot> slots, std::vector<PairContact> contacts) {
  // Every rank starts with every particle; each keeps its share at the end.
  sort_by_id(p_);
  n_owned_ = p_.size();
  for (std::size_t i = 1; i < p_.size(); ++i)
    if (p_.id[i] == p_.id[i - 1]) throw Error(fmt::format("particle id {} is given twice", p_.label[i]));
  pairs_ = make_pair_table(sc_);
  walls_ = make_walls(sc_);
  wall_states_.resize(walls_.size());
  motion_ = ContainerMotion(sc_.container.vibration);
  timestep_ = choose_time_step(sc_, motion_);
  dt_ = timestep_.dt;
  const auto &c = sc_.container;
  domain_.lo = c.origin;
  domain_.hi = c.origin + c.size;
  for (int k = 0; k < 2; ++k) domain_.periodic[k] = c.periodic[k];
  double dmin = 1e300, rmax = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    dmin = std::min(dmin, 2 * p_.radius[i]);
    rmax = std::max(rmax, p_.radius[i]);
  }
  list_.set_skin(sc_.skin.value_or(p_.size() ? 0.1 * dmin : 0.0));
  for (int k = 0; k < 2; ++k)
    if (domain_.periodic[k] && domain_.length(k) <= 2 * (2 * rmax + list_.skin()))
      throw Error(fmt::format("a periodic direction must be longer than twice the neighbour cut-off ({:.3g} m)",
                              2 * (2 * rmax + list_.skin())),
                  sc_.place_of("container.size"), "container.size");
  // a particle this far outside the container is lost
  const double span = std::max({c.size.x, c.size.y, c.size.z});
  double amplitude = 0;
  for (const auto &t : c.vibration) amplitude += t.amplitude;
  lost_below_ = c.origin.z - span - amplitude;
  lost_above_ = c.origin.z + c.size.z + 10 * span;
  for (int k = 0; k < 2; ++k) {
    lost_lo_[k] = c.origin[k] - span - amplitude;
    lost_hi_[k] = c.origin[k] + c.size[k] + span + amplitude;
  }
  ChargingSetup charging;
  charging.enabled = sc_.charging.enabled;
  charging.law.cutoff = sc_.charging.cutoff;
  charging.law.eps_over_cutoff = kVacuumPermittivity / sc_.charging.cutoff * sc_.charging.speedup;
  using T = ChargingSpec::Transfer;
  charging.law.rule = sc_.charging.transfer == T::Growing   ? TransferRule::Growing
                      : sc_.charging.transfer == T::NewArea ? TransferRule::NewArea
                                                            : TransferRule::Reversible;
  charging.law.area = sc_.charging.geometric_area ? AreaModel::Geometric : AreaModel::Hertz;
  external_ = ExternalField(sc_);
  charging.external_field = external_.at({}, 0.0);
  charging.particle_field = sc_.field_solver != FieldSolverKind::None;
  // the solvers give the field's gradient, for the field at contact points
  charging.field_gradient = charging.enabled && sc_.field_solver != FieldSolverKind::None;
  choose_imaged_walls(sc_, walls_);  // (refuses conductors the solver cannot hold, before it is made)
  if (sc_.field_solver == FieldSolverKind::Direct) {
    if (domain_.any_periodic())
      throw Error("field.solver = \"direct\" sums in free space and cannot take periodic directions",
                  sc_.place_of("field.solver"), "field.solver");
    if (sc_.field_images && !sc_.image_order)
      image_order_ = choose_image_order(box_probe(c.origin, c.size), rest_planes(), sc_.field_accuracy);
    solver_ = make_direct_solver(!sc_.field_images ? ImageSeries{0, false}
                                 : image_order_     ? image_order_->series
                                                    : ImageSeries{*sc_.image_order, false});
  } else if (sc_.field_solver == FieldSolverKind::Mesh) {
    // the mesh takes the box's conducting faces as boundary conditions, and their near images
    // (every rank holds every particle here: the cut-off is the same on all)
    double volume = 0;
    for (std::size_t i = 0; i < p_.size(); ++i) volume += 4.0 / 3.0 * std::numbers::pi * std::pow(p_.radius[i], 3);
    mesh_.emplace();
    solver_ = make_mesh_solver(sc_, rmax, &*mesh_, &comm_, p_.size(), volume);  // under MPI each rank holds its planes
  }
  field_gradient_ = charging.field_gradient;
  if (solver_) solver_->want_gradient(field_gradient_);
  contacts_.configure(sc_.contact.model, &pairs_, charging, static_cast<int>(sc_.species.size()));
  // a pair across a rank boundary is computed by the rank of its lower-id member, which sends the result
  if (comm_.parallel())
    contacts_.set_pair_exchange([this](std::vector<PartnerShare> &shares, std::vector<double> *dq) {
      const auto t0 = std::chrono::steady_clock::now();
      exchange_.exchange_pair_shares(comm_, shares, dq);
      times_.exchange += seconds_since(t0);
    });
  // each grain's work function: its material's, plus a seeded normal spread
  Rng spread(sc_.seed ^ 0x5eed5eed5eedULL);
  relaxing_ = false;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const auto &m = sc_.materials[static_cast<std::size_t>(p_.material[i])];
    if (fresh)
      p_.work_function[i] = m.work_function + (m.work_function_spread > 0 ? m.work_function_spread * spread.normal() : 0.0);
    relaxing_ = relaxing_ || m.charge_relaxation_time.has_value();
  }
  for (const auto &m : sc_.materials)
    relax_factor_.push_back(m.charge_relaxation_time ? std::exp(-dt_ / *m.charge_relaxation_time) : 1.0);
  update_walls();
  if (const auto problem = particle_problem()) throw *problem;
  const std::size_t nw = walls_.size();
  if (fresh) {
    double q = 0;
    for (std::size_t i = 0; i < p_.size(); ++i) q += p_.charge[i] + p_.charge_sent_to_ground[i];
    initial_charge_ = q;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      domain_.wrap(p_.x[i]);
      p_.x_listed[i] = p_.x[i];
    }
    slots.assign(p_.size() * nw, WallSlot{});
  }
  // this rank's block, then to the regions
  const auto [b, e] = block_of(comm_, p_.size());
  // in place: at 1e6 particles a copy of them is a quarter of the run's memory
  keep_only(p_, b, e);
  n_owned_ = p_.size();
  contacts_.resize_walls(n_owned_, nw);
  keep_only(slots, b * nw, e * nw);
  contacts_.set_wall_slots(std::move(slots));
  reach_ = 2 * rmax + list_.skin();
  distribute(&contacts, true);
  if (fresh) compute_forces(false);  // a resumed run has them from its checkpoint
}

void Simulation::distribute(std::vector<PairContact> *contacts, bool rebalance) {
  if (rebalance && comm_.parallel()) {
    std::vector<Vec3> x(p_.x_listed.begin(), p_.x_listed.begin() + static_cast<std::ptrdiff_t>(n_owned_));
    decomp_.balance(comm_, x, domain_);
    balanced_at_ = steps_;
    // a rank's part of a periodic direction must not see a particle twice, through both ends
    for (int k = 0; k < 2; ++k)
      for (int r = 0; decomp_.cut(k) && r < decomp_.ranks(); ++r) {
        const double width = decomp_.region(r).hi[k] - decomp_.region(r).lo[k];
        if (width < 2 * reach_)
          throw Error(fmt::format("{} ranks cut the periodic {} direction into parts of {:.3g} m, under twice the "
                                  "neighbour cut-off ({:.3g} m): use fewer ranks or a larger container",
                                  comm_.size(), "xyz"[k], width, 2 * reach_),
                      sc_.place_of("container.size"), "container.size");
      }
  }
  const std::size_t nw = walls_.size();
  std::vector<WallSlot> slots = std::move(contacts_.wall_slots_);
  std::vector<PairContact> none;
  exchange_.migrate(comm_, decomp_, p_, n_owned_, slots, nw, contacts ? *contacts : none);
  n_owned_ = p_.size();
  contacts_.set_owned(n_owned_, std::move(slots));
  exchange_.make_ghosts(comm_, decomp_, domain_, p_, reach_);
  layout_ = CellLayout{};
  const Region &mine = decomp_.region(comm_.rank());
  for (int k = 0; k < 3; ++k) {
    layout_.wrap[k] = domain_.periodic[k] && !decomp_.cut(k);
    layout_.shift[k] = domain_.periodic[k] && decomp_.cut(k);
    layout_.centre[k] = layout_.shift[k] ? 0.5 * (mine.lo[k] + mine.hi[k]) : 0.0;
  }
  if (contacts) list_.build(p_, domain_, n_owned_, *contacts, layout_);
  else list_.build_keeping(p_, domain_, layout_);
  exchange_.index_shared_pairs(list_, p_);
}

std::vector<Vec3> Simulation::wall_points() const {
  std::vector<Vec3> pts;
  for (const auto &s : wall_states_) pts.push_back(s.point);
  return pts;
}

void Simulation::update_walls() {
  const Vec3 offset = motion_.offset(container_moving_ ? time_ : 0.0);
  const Vec3 vel = container_moving_ ? motion_.velocity(time_) : Vec3{};
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    wall_states_[w].point = walls_[w].point + (walls_[w].moves ? offset : Vec3{});
    wall_states_[w].velocity = walls_[w].moves ? vel : Vec3{};
  }
}

// Under MPI: the charges the field solver needs, in id order, as one process holds
// them, so that every sum runs as there: every charge, or for a solver with a reach
// (the mesh) the ones near this rank's particles. owned and local: where this rank's
// own particles, and all of its particles (ghosts too), are in all_.
void Simulation::collect_charges(std::vector<std::size_t> &owned, std::vector<std::size_t> &local) {
  struct Charge {
    std::int64_t id;
    Vec3 x;
    double q;
  };
  std::vector<Charge> mine(n_owned_);
  double largest = 0;
  for (std::size_t i = 0; i < n_owned_; ++i) {
    mine[i] = {p_.id[i], p_.x[i], p_.charge[i]};
    largest = std::max(largest, std::fabs(p_.charge[i]));
  }
  std::vector<Charge> all;
  if (const double reach = solver_->reach(); reach > 0) {
    // the solver needs only the charges near this rank's particles: each rank sends
    // its own within reach (plus the ghosts' reach) of another's region
    const double margin = reach + reach_ + list_.skin();
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(comm_.size()));
    for (std::size_t i = 0; i < n_owned_; ++i)
      for (int r = 0; r < comm_.size(); ++r)
        if (r != comm_.rank() && decomp_.distance(p_.x[i], r, domain_) < margin) {
          auto &out = send[static_cast<std::size_t>(r)];
          const auto *b = reinterpret_cast<const unsigned char *>(&mine[i]);
          out.insert(out.end(), b, b + sizeof(Charge));
        }
    all = mine;
    for (const auto &in : comm_.all_to_all(send))
      for (std::size_t at = 0; at + sizeof(Charge) <= in.size(); at += sizeof(Charge)) {
        Charge c;
        std::memcpy(&c, in.data() + at, sizeof c);
        all.push_back(c);
      }
    solver_->set_totals(static_cast<std::size_t>(comm_.sum(static_cast<std::int64_t>(n_owned_))), comm_.max(largest));
  } else {
    all = comm_.all_gather(mine);
  }
  std::sort(all.begin(), all.end(), [](const Charge &a, const Charge &b) { return a.id < b.id; });
  all_.id.resize(all.size());
  all_.x.resize(all.size());
  all_.charge.resize(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    all_.id[k] = all[k].id;
    all_.x[k] = all[k].x;
    all_.charge[k] = all[k].q;
  }
  owned.resize(n_owned_);
  local.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    local[i] = static_cast<std::size_t>(std::lower_bound(all_.id.begin(), all_.id.end(), p_.id[i]) - all_.id.begin());
    if (i < n_owned_) owned[i] = local[i];
  }
}

// The mesh over a conducting floor need only reach the highest particle (then its padding): the
// grid's top follows it in steps of a sixteenth of the box's height (mesh_cover), chosen from the
// particles at each whole refresh alone, so that a resumed run picks the same grids. Every grid
// keeps the splitting chosen for the whole box, so the short-range part (and a refresh of it
// alone) is the same on all of them. The grid before is kept, for a top that goes back and forth.
void Simulation::follow_particles_top() {
  double floor = sc_.container.origin.z;
  for (const auto &pl : planes_)
    if (pl.normal.z > 0.5) floor = pl.point.z;  // where the floor is now
  double top = floor;  // every particle's: the field is taken at the uncharged ones too
  for (std::size_t i = 0; i < n_owned_; ++i) top = std::max(top, p_.x[i].z);
  const double cover = mesh_cover(comm_.max(top) - floor, sc_.container.size.z);
  if (cover == mesh_->cover) return;
  if (!spare_mesh_ || spare_parameters_.cover != cover) {
    spare_mesh_ = make_mesh_solver(sc_, 0, &spare_parameters_, &comm_, 0, 0, cover, mesh_->cutoff);
    spare_mesh_->want_gradient(field_gradient_);
  }
  std::swap(solver_, spare_mesh_);
  std::swap(*mesh_, spare_parameters_);
}

void Simulation::update_field(bool near_only) {
  // the conducting faces where they are now: the images move with the container
  planes_.clear();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].imaged) planes_.push_back({wall_states_[w].point, walls_[w].normal});
  if (!near_only && mesh_ && mesh_->top_follows) follow_particles_top();
  if (!comm_.parallel()) {  // the particles are in id order already
    if (near_only) {
      std::vector<std::size_t> every(p_.size());
      for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
      solver_->near_part(p_, every, planes_, p_.efield_far, p_.efield);
      if (const auto *grad = solver_->gradient()) p_.efield_grad = *grad;
      return;
    }
    field_energy_ = solver_->compute(p_, planes_, p_.efield);
    if (const auto *far = solver_->far_part()) p_.efield_far = *far;
    if (const auto *grad = solver_->gradient()) p_.efield_grad = *grad;
    return;
  }
  std::vector<std::size_t> owned, local;
  collect_charges(owned, local);
  if (near_only) {
    far_all_.assign(all_.size(), Vec3{});
    for (std::size_t i = 0; i < p_.size(); ++i) far_all_[local[i]] = p_.efield_far[i];
    solver_->near_part(all_, local, planes_, far_all_, all_field_);
    for (std::size_t i = 0; i < p_.size(); ++i) p_.efield[i] = all_field_[local[i]];
    copy_gradient(local);
    return;
  }
  const double my_energy = solver_->compute_part(all_, owned, local, planes_, all_field_);
  for (std::size_t i = 0; i < p_.size(); ++i) p_.efield[i] = all_field_[local[i]];
  copy_gradient(local);
  if (const auto *far = solver_->far_part())
    for (std::size_t i = 0; i < p_.size(); ++i) p_.efield_far[i] = (*far)[local[i]];
  // the energy, summed in rank order (to round-off of the one-process sum)
  field_energy_ = 0;
  for (double e : comm_.all_gather(std::vector<double>{my_energy})) field_energy_ += e;
}

std::vector<ConductingPlane> Simulation::rest_planes() const {
  std::vector<ConductingPlane> planes;
  for (const Wall &w : walls_)
    if (w.imaged) planes.push_back({w.point, w.normal});
  return planes;
}

std::string Simulation::field_report(std::int64_t particles) const {
  if (sc_.field_solver != FieldSolverKind::Direct || !sc_.field_images) return {};
  const auto &c = sc_.container;
  const ImageOrderChoice choice =
      image_order_ ? *image_order_
                   : choose_image_order(box_probe(c.origin, c.size), rest_planes(), sc_.field_accuracy, *sc_.image_order);
  const ImageSeries &s = choice.series;
  const std::string series = s.extrapolated ? fmt::format("orders {} and {} extrapolated", s.order, s.highest())
                                            : fmt::format("image order {}", s.order);
  std::string out = fmt::format("direct field  {}{}, {} images a charge, estimated relative rms field error {:.2g} "
                                "(field.accuracy {:.2g})\n",
                                series, image_order_ ? " (chosen)" : "", choice.images, choice.error, sc_.field_accuracy);
  if (!choice.reached)
    out += fmt::format("warning: the direct sum's images reach {:.2g}, not field.accuracy = {:.2g}{}: between opposite "
                       "conducting faces the series converges as 1/order^2. field.solver = \"mesh\" holds the box's "
                       "faces exactly\n",
                       choice.error, sc_.field_accuracy,
                       image_order_ ? fmt::format(" (the order is chosen up to {})", kMaxChosenImageOrder) : "");
  // a refresh sums every charge's field and its images' at every particle
  const double n = static_cast<double>(particles);
  const double terms = n * n * (1.0 + static_cast<double>(choice.images));
  if (terms > 1e9)
    out += fmt::format("warning: each refresh of the direct field sums {:.2g} charge-image terms (about {:.0f} s at 1e9 "
                       "a second; field.update_interval = {}): lower field.image_order, or use field.solver = \"mesh\"\n",
                       terms, terms / 1e9, sc_.field_update_interval);
  return out;
}

void Simulation::copy_gradient(const std::vector<std::size_t> &local) {
  const auto *grad = solver_->gradient();
  if (!grad) return;
  for (std::size_t i = 0; i < p_.size(); ++i) p_.efield_grad[i] = (*grad)[local[i]];
}

void Simulation::prepare_grid_output() {
  if (solver_) solver_->gather_grid();
}

void Simulation::compute_forces(bool kick, bool drift_next) {
  // the field of the charges as they are before this step's exchange
  // (the far part every field.update_interval steps; the near part alone in between, when asked)
  const bool whole = steps_ % sc_.field_update_interval == 0;
  const bool near = !whole && sc_.short_range_interval > 0 && steps_ % sc_.short_range_interval == 0;
  if (solver_ && (whole || near)) {
    const auto t0 = std::chrono::steady_clock::now();
    update_field(near);
    times_.field += seconds_since(t0);
  }
  // the electrodes' and the uniform field: one vector when it is the same everywhere, else at each centre
  const Vec3 e = external_.at({}, time_);
  const bool local = !external_.uniform();
  if (local) {
    external_at_.resize(p_.size());  // ghosts too: a contact takes the mean of its two centres'
    for_each_index(static_cast<std::int64_t>(p_.size()), [&](std::int64_t i) {
      external_at_[static_cast<std::size_t>(i)] = external_.at(p_.x[static_cast<std::size_t>(i)], time_);
    });
  }
  contacts_.set_external_field(e, local ? &external_at_ : nullptr);
  // the body forces (gravity along -z, q E on each charge) and, in a step, the second
  // half kick, on each block of particles as soon as its contact forces are final
  const double g = sc_.gravity, dt = dt_;
  const bool with_field = solver_ != nullptr;
  // no field anywhere: q E is zero, and the charges need not be read (on a large bed, 8 B a particle)
  const bool field_on_charges = with_field || local || norm2(e) != 0;
  // the runaway test of each charge, once it is final, while it is in the cache (with relaxation
  // the charges change after this: charge_problem() looks at them itself)
  const bool check_charges = kick && sc_.charging.enabled && !relaxing_;
  runaway_.store(kNoRunaway, std::memory_order_relaxed);
  const ContactForces::BlockDone finish = [&](std::int64_t b, std::int64_t end, Vec3 *f, Vec3 *t) {
    const double *mass = p_.mass.data(), *charge = p_.charge.data();
    if (check_charges)
      for (std::int64_t ii = b; ii < end; ++ii)
        if (runaway(static_cast<std::size_t>(ii))) {
          // the lowest such particle of all blocks, whichever thread finds it
          std::int64_t seen = runaway_.load(std::memory_order_relaxed);
          while (ii < seen && !runaway_.compare_exchange_weak(seen, ii, std::memory_order_relaxed)) {
          }
          break;
        }
    for (std::int64_t ii = b; ii < end; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      Vec3 fi = f[ii - b];
      fi.z -= mass[i] * g;
      if (field_on_charges) {
        const Vec3 ext = local ? external_at_[i] : e;
        fi += charge[i] * (with_field ? ext + p_.efield[i] : ext);
      }
      f[ii - b] = fi;
    }
    // the state keeps the forces unless the next step's first half kick spends them now
    if (!(kick && drift_next) && f != p_.f.data() + b)
      for (std::int64_t ii = b; ii < end; ++ii) {
        p_.f[static_cast<std::size_t>(ii)] = f[ii - b];
        p_.t[static_cast<std::size_t>(ii)] = t[ii - b];
      }
    if (!kick) return;
    kick_block(p_, b, end, dt, true, drift_next, f, t);
    if (!drift_next) return;
    // the next step's rebuild test
    bool moved = false;
    for (std::int64_t ii = b; ii < end && !moved; ++ii)
      moved = list_.moved_too_far(static_cast<std::size_t>(ii), p_.x[static_cast<std::size_t>(ii)]);
    if (moved) moved_far_.store(true, std::memory_order_relaxed);
  };
  moved_far_.store(false, std::memory_order_relaxed);
  const ContactStats stats = contacts_.compute(p_, list_, domain_, walls_, wall_states_, dt_, &finish);
  const auto problem = contact_problem(stats);
  comm_.agree(problem ? &*problem : nullptr);
}

std::optional<Error> Simulation::contact_problem(const ContactStats &stats) const {
  if (stats.max_overlap_ratio > sc_.max_overlap) {
    const auto i = static_cast<std::size_t>(stats.worst_particle);
    return Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} at ({:.4g}, {:.4g}, {:.4g}) m overlaps by "
                             "{:.1f} % of its radius (limit simulation.max_overlap = {:.1f} %). The step dt = {:.3g} s "
                             "is too large for the impact speeds here, or the modulus too soft: halve simulation.dt",
                             time_, steps_, p_.label[i], p_.x[i].x, p_.x[i].y, p_.x[i].z, 100 * stats.max_overlap_ratio,
                             100 * sc_.max_overlap, dt_),
                 sc_.place_of("simulation.dt"), "simulation.dt");
  }
  if (stats.through_wall_particle >= 0) {
    const auto i = static_cast<std::size_t>(stats.through_wall_particle);
    return Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} passed through wall '{}' (centre at "
                             "({:.4g}, {:.4g}, {:.4g}) m, behind the wall). Halve simulation.dt",
                             time_, steps_, p_.label[i], walls_[static_cast<std::size_t>(stats.through_wall)].name, p_.x[i].x,
                             p_.x[i].y, p_.x[i].z),
                 sc_.place_of("simulation.dt"), "simulation.dt");
  }
  return std::nullopt;
}

std::optional<Error> Simulation::particle_problem() const {
  for (std::size_t i = 0; i < n_owned_; ++i) {
    const Vec3 &x = p_.x[i], &v = p_.v[i];
    if (!std::isfinite(x.x + x.y + x.z + v.x + v.y + v.z + p_.w[i].x + p_.w[i].y + p_.w[i].z))
      return Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} has a non-finite position or velocity; "
                               "halve simulation.dt",
                               time_, steps_, p_.label[i]),
                   sc_.place_of("simulation.dt"), "simulation.dt");
    bool outside = !(x.z >= lost_below_ && x.z <= lost_above_);
    for (int k = 0; k < 2; ++k)  // sideways, where no period brings it back
      outside = outside || (!domain_.periodic[k] && !(x[k] >= lost_lo_[k] && x[k] <= lost_hi_[k]));
    if (outside)
      return Error(fmt::format("particle {} left the container at t = {:.6g} s (step {}): now at ({:.4g}, {:.4g}, {:.4g}) m. "
                               "If it was thrown out, close the top or lower the vibration; else halve simulation.dt",
                               p_.label[i], time_, steps_, x.x, x.y, x.z),
                   sc_.place_of("simulation.dt"), "simulation.dt");
  }
  return std::nullopt;
}

void Simulation::step(bool next_follows) {
  bool moved;
  if (ahead_) {  // the last step did the drift
    moved = moved_far_.load(std::memory_order_relaxed) || !list_.fits(p_);
    ahead_ = false;
  } else {
    kick_drift(p_, n_owned_, dt_);
    moved = list_.needs_rebuild(p_, n_owned_);
  }
  time_ += dt_;
  update_walls();
  auto t0 = std::chrono::steady_clock::now();
  const bool rebuild = comm_.any(moved);
  times_.exchange += seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (rebuild) {
    const auto problem = particle_problem();
    comm_.agree(problem ? &*problem : nullptr);
    // the histories by id, before the particles move between ranks (one process: they stay in the list)
    std::vector<PairContact> contacts;
    if (comm_.parallel()) contacts = list_.contacts(p_, n_owned_);
    for (std::size_t i = 0; i < n_owned_; ++i) {
      domain_.wrap(p_.x[i]);
      p_.x_listed[i] = p_.x[i];
    }
    distribute(comm_.parallel() ? &contacts : nullptr, steps_ - balanced_at_ >= sc_.rebalance_every);
    migrations_ += static_cast<std::int64_t>(exchange_.sent());
    times_.rebuild += seconds_since(t0);
  } else {
    exchange_.update_ghosts(comm_, p_);
    times_.exchange += seconds_since(t0);
  }
  compute_forces(true, next_follows);  // with the second half kick
  if (relaxing_) relax_charges();
  if (sc_.charging.enabled) {
    const auto problem = charge_problem();
    const auto t1 = std::chrono::steady_clock::now();
    comm_.agree(problem ? &*problem : nullptr);
    times_.exchange += seconds_since(t1);
  }
  ++steps_;
  ahead_ = next_follows;
}

bool Simulation::runaway(std::size_t i) const {
  // A grain whose own surface field passes 1 GV/m (300 times air breakdown) has a charge no
  // grain can hold: the exchange ran away.
  return !(std::fabs(p_.charge[i]) * kCoulomb <= kRunawayField * p_.radius[i] * p_.radius[i]);
}

std::optional<Error> Simulation::charge_problem() const {
  std::int64_t bad = -1;
  if (!relaxing_) {  // found as the step's forces were finished
    const std::int64_t first = runaway_.load(std::memory_order_relaxed);
    if (first != kNoRunaway) bad = first;
  } else {
    for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(n_owned_) && bad < 0; ++ii)
      if (runaway(static_cast<std::size_t>(ii))) bad = ii;
  }
  if (bad < 0) return std::nullopt;
  const auto i = static_cast<std::size_t>(bad);
  return Error(fmt::format("runaway charge at t = {:.6g} s (step {}): particle {} holds {:.3g} C, a surface field of "
                           "{:.3g} V/m, past 1e9 V/m. Lower charging.speedup (now {:g}) or the uniform field, or "
                           "raise charging.cutoff_distance",
                           time_, steps_, p_.label[i], p_.charge[i],
                           std::fabs(p_.charge[i]) * kCoulomb / (p_.radius[i] * p_.radius[i]), sc_.charging.speedup),
               sc_.place_of("charging.speedup"), "charging.speedup");
}

void Simulation::relax_charges() {
  for_each_index(static_cast<std::int64_t>(n_owned_), [&](std::int64_t ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double q = p_.charge[i];
    const double kept = q * relax_factor_[static_cast<std::size_t>(p_.material[i])];
    p_.charge_sent_to_ground[i] += q - kept;
    p_.charge[i] = kept;
  });
}

namespace {
double wall_charge_of(const RunState &st, std::size_t nw, std::size_t w) {
  double sum = 0;
  for (std::size_t i = 0; i < st.particles.size(); ++i) sum += st.wall_slots[i * nw + w].charge;
  return sum;
}
}  // namespace

std::vector<double> Simulation::wall_charges(const RunState &st) const {
  std::vector<double> out;
  for (std::size_t w = 0; w < walls_.size(); ++w) out.push_back(wall_charge_of(st, walls_.size(), w) + 0.0);
  return out;
}

double Simulation::total_charge(const RunState &st) const {
  const Particles &p = st.particles;
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.charge[i] + p.charge_sent_to_ground[i];
  for (std::size_t w = 0; w < walls_.size(); ++w) sum += wall_charge_of(st, walls_.size(), w);
  return sum;
}

void Simulation::check_charge_conservation(const RunState &st) const {
  std::optional<Error> problem;
  if (comm_.root()) {
    const Particles &p = st.particles;
    double scale = 0;
    for (std::size_t i = 0; i < p.size(); ++i) scale += std::fabs(p.charge[i]) + std::fabs(p.charge_sent_to_ground[i]);
    for (std::size_t w = 0; w < walls_.size(); ++w) scale += std::fabs(wall_charge_of(st, walls_.size(), w));
    const double total = total_charge(st);
    const double drift = total - initial_charge_;
    if (std::fabs(drift) > 1e-12 * scale + 1e-30)
      problem = Error(fmt::format("charge is not conserved at t = {:.6g} s: particles, walls and ground hold {:.6g} C, "
                                  "{:.3g} C more than at the start (scale {:.3g} C). This is a bug: please report it "
                                  "with the scenario",
                                  time_, total, drift, scale));
  }
  comm_.agree(problem ? &*problem : nullptr);
}

Observables Simulation::observe(const RunState &st) const {
  const Particles &p = st.particles;
  const std::size_t nw = walls_.size();
  Observables o;
  o.time = time_;
  double mass = 0, mz = 0;
  o.top_height = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    o.ke_translational += 0.5 * p.mass[i] * norm2(p.v[i]);
    o.ke_rotational += 0.5 * p.inertia(i) * norm2(p.w[i]);
    mass += p.mass[i];
    mz += p.mass[i] * p.x[i].z;
    o.top_height = std::max(o.top_height, p.x[i].z + p.radius[i]);
  }
  o.com_height = mass > 0 ? mz / mass : 0;
  if (p.size() == 0) o.top_height = 0;
  o.contacts_particle = st.contacts_particle;
  for (const WallSlot &s : st.wall_slots) o.contacts_wall += s.h.area > 0;
  o.container_offset = motion_.offset(time_);
  for (std::size_t w = 0; w < nw; ++w) {
    Vec3 force;  // on the wall, summed in id order
    for (std::size_t i = 0; i < p.size(); ++i) force -= st.wall_slots[i * nw + w].force;
    o.wall_normal_force.push_back(0.0 - dot(force, walls_[w].normal) + 0.0);
    o.wall_charge.push_back(wall_charge_of(st, nw, w) + 0.0);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    o.particle_charge += p.charge[i];
    o.charge_to_ground += p.charge_sent_to_ground[i];
    // the surface field of a grain from its own charge, plus the uniform field
    const Vec3 around = external_.at(p.x[i], time_) + (solver_ ? p.efield[i] : Vec3{});
    o.max_surface_field = std::max(o.max_surface_field,
                                   std::fabs(p.charge[i]) * kCoulomb / (p.radius[i] * p.radius[i]) + norm(around));
  }
  o.field_energy = field_energy_;
  return o;
}

}  // namespace tribo
