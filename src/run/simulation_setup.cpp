// Setting up a Simulation: the particles placed or given, the walls, the time step, the
// charging, the field solver, and each rank's share of the particles with their ghosts.
#include <algorithm>
#include <cmath>
#include <new>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "io/particles_csv.hpp"
#include "particles/initial_state.hpp"
#include "particles/numbering.hpp"
#include "particles/placement.hpp"
#include "run/simulation.hpp"
#include "run/simulation_parts.hpp"

namespace tribo {

namespace {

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
  if (fresh) flow_ = Flow(sc_);  // a resumed run's came from its checkpoint
  flow_warned_.assign(flow_.feeders.size(), false);
  double dmin = 1e300, rmax = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    dmin = std::min(dmin, 2 * p_.radius[i]);
    rmax = std::max(rmax, p_.radius[i]);
  }
  if (!flow_.feeders.empty()) {  // the grains to come count too
    dmin = std::min(dmin, 2 * flow_.min_fed_radius());
    rmax = std::max(rmax, flow_.max_fed_radius());
  }
  list_.set_skin(sc_.skin.value_or(dmin < 1e300 ? 0.1 * dmin : 0.0));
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
  field_gradient_ = charging.field_gradient;
  make_field_solver(rmax);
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
  use_step(dt_);
  // when the field is due: a conducting face left behind by the moving container counts its motion
  bool static_conductor = false;
  for (const Wall &w : walls_) static_conductor = static_conductor || (w.imaged && !w.moves && !c.vibration.empty());
  refresh_ = FieldRefresh(sc_.field_update_interval, refresh_limits(sc_.field_accuracy, 0.5 * dmin, charging_field_scale()),
                          sc_.charging.enabled || relaxing_, static_conductor, static_cast<std::int64_t>(p_.size()));
  update_walls();
  if (const auto problem = particle_problem()) throw *problem;
  const std::size_t nw = walls_.size();
  if (fresh && flow_.on) {
    // fed grains take ids (and labels) after every particle's
    std::int64_t top = -1;
    for (std::size_t i = 0; i < p_.size(); ++i) top = std::max({top, p_.id[i], p_.label[i]});
    flow_.next_id = top + 1;
    flow_.departed_wall_charge.assign(walls_.size(), 0.0);
  }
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
  population_ = static_cast<std::int64_t>(p_.size());  // every rank holds them all here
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

void Simulation::distribute(std::vector<PairContact> *contacts, bool rebalance, std::vector<WallSlot> *given) {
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
  // one process: the histories carried over row by row (nothing migrates)
  if (!contacts) contacts_.pair_contacts().keep(list_, p_);
  const std::size_t nw = walls_.size();
  // the wall contacts travel in their dense form; one process keeps its own (nothing migrates)
  // unless grains came or went (`given`)
  std::vector<WallSlot> slots = given ? std::move(*given) : comm_.parallel() ? contacts_.wall_slots() : std::vector<WallSlot>{};
  std::vector<PairContact> none;
  exchange_.migrate(comm_, decomp_, p_, n_owned_, slots, nw, contacts ? *contacts : none);
  n_owned_ = p_.size();
  if (comm_.parallel() || given) contacts_.set_owned(n_owned_, slots);
  exchange_.make_ghosts(comm_, decomp_, domain_, p_, reach_);
  layout_ = CellLayout{};
  const Region &mine = decomp_.region(comm_.rank());
  for (int k = 0; k < 3; ++k) {
    layout_.wrap[k] = domain_.periodic[k] && !decomp_.cut(k);
    layout_.shift[k] = domain_.periodic[k] && decomp_.cut(k);
    layout_.centre[k] = layout_.shift[k] ? 0.5 * (mine.lo[k] + mine.hi[k]) : 0.0;
  }
  list_.build(p_, domain_, n_owned_, layout_);
  contacts_.pair_contacts().carry_over(list_, p_, contacts);
  exchange_.index_shared_pairs(list_, p_);
}

void Simulation::use_step(double dt) {
  dt_ = dt;
  relax_factor_.clear();
  for (const auto &m : sc_.materials)
    relax_factor_.push_back(m.charge_relaxation_time ? std::exp(-dt_ / *m.charge_relaxation_time) : 1.0);
}

// The field the charging law weighs against the work functions (V/m): the largest difference of
// the materials' work functions, two spreads included, over the cut-off distance (0: no charging).
double Simulation::charging_field_scale() const {
  if (!sc_.charging.enabled || sc_.charging.cutoff <= 0) return 0;
  double lowest = 0, highest = 0, spread = 0;
  for (std::size_t k = 0; k < sc_.materials.size(); ++k) {
    const auto &m = sc_.materials[k];
    lowest = k == 0 ? m.work_function : std::min(lowest, m.work_function);
    highest = k == 0 ? m.work_function : std::max(highest, m.work_function);
    spread = std::max(spread, m.work_function_spread);
  }
  return (highest - lowest + 2 * spread) / sc_.charging.cutoff;
}

}  // namespace tribo
