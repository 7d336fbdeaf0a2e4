#include "run/simulation.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "core/constants.hpp"
#include "core/parallel.hpp"
#include "integrate/verlet.hpp"
#include "field/mesh_solver.hpp"
#include "io/particles_csv.hpp"
#include "particles/placement.hpp"

namespace tribo {

Simulation::Simulation(const Scenario &sc) : sc_(sc) {
  Rng rng(sc.seed);
  p_ = sc.from_csv.empty() ? place_particles(sc, rng) : read_particles_csv(sc, sc.from_csv);
  init(true);
}

Simulation::Simulation(const Scenario &sc, Particles particles) : sc_(sc), p_(std::move(particles)) { init(true); }

Simulation::Simulation(const Scenario &sc, ByteReader &r) : sc_(sc) {
  time_ = r.value<double>();
  steps_ = r.value<std::int64_t>();
  field_energy_ = r.value<double>();
  initial_charge_ = r.value<double>();
  const auto n = r.value<std::uint64_t>();
  p_.for_each_field([&](auto &a) { r.vector(a); });
  bool ok = true;
  p_.for_each_field([&](auto &a) { ok = ok && a.size() == n; });
  for (std::size_t i = 0; ok && i < p_.size(); ++i)
    ok = p_.species[i] >= 0 && static_cast<std::size_t>(p_.species[i]) < sc.species.size() && p_.material[i] >= 0 &&
         static_cast<std::size_t>(p_.material[i]) < sc.materials.size() && p_.radius[i] > 0 && p_.radius[i] <= 1 &&
         p_.mass[i] > 0 && std::isfinite(p_.mass[i]) && p_.inertia[i] > 0 && std::isfinite(p_.inertia[i]) &&
         std::isfinite(p_.charge[i]) && std::isfinite(p_.work_function[i]) && std::isfinite(p_.charge_sent_to_ground[i]);
  ok = ok && std::isfinite(time_) && steps_ >= 0 && std::isfinite(initial_charge_);
  if (!ok) throw Error("the checkpoint's particles are inconsistent with its scenario (damaged file)");
  init(false);
  list_.load(r);
  if (list_.pair_count() > 0 && list_.by_partner_first_.size() != p_.size() + 1)
    throw Error("the checkpoint's neighbour list does not match its particles");
  contacts_.load(r);
}

void Simulation::save(ByteWriter &w) const {
  w.value(time_);
  w.value(steps_);
  w.value(field_energy_);
  w.value(initial_charge_);
  w.value<std::uint64_t>(p_.size());
  p_.for_each_field([&](const auto &a) { w.vector(a); });
  list_.save(w);
  contacts_.save(w);
}

void Simulation::init(bool fresh) {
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
  if (sc_.field_solver == FieldSolverKind::Direct) {
    if (domain_.any_periodic())
      throw Error("field.solver = \"direct\" sums in free space and cannot take periodic directions",
                  sc_.place_of("field.solver"), "field.solver");
    solver_ = make_direct_solver(sc_.field_images ? sc_.image_order : 0);
    for (auto &w : walls_) w.imaged = sc_.field_images && w.container_face && w.electrical == WallElectrical::Grounded;
  } else if (sc_.field_solver == FieldSolverKind::Mesh) {
    // the mesh takes the box's conducting faces as boundary conditions, and their near images
    solver_ = make_mesh_solver(sc_, rmax);
    for (auto &w : walls_) w.imaged = w.container_face && w.electrical == WallElectrical::Grounded;
  }
  contacts_.configure(sc_.contact.model, &pairs_, charging, static_cast<int>(sc_.species.size()));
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
  if (fresh) initial_charge_ = total_charge();
  contacts_.resize_walls(p_.size(), walls_.size());
  update_walls();
  check_particles();
  if (!fresh) return;  // the list, contact state and forces come from the checkpoint
  list_.build(p_, domain_);
  compute_forces();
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

void Simulation::update_field() {
  // the conducting faces where they are now: the images move with the container
  planes_.clear();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].imaged) planes_.push_back({wall_states_[w].point, walls_[w].normal});
  field_energy_ = solver_->compute(p_, planes_, p_.efield);
}

void Simulation::compute_forces() {
  // the field of the charges as they are before this step's exchange
  if (solver_ && steps_ % sc_.field_update_interval == 0) update_field();
  // the electrodes' and the uniform field: one vector when it is the same everywhere, else at each centre
  const Vec3 e = external_.at({}, time_);
  const bool local = !external_.uniform();
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  if (local) {
    external_at_.resize(p_.size());
    for_each_index(n, [&](std::int64_t i) { external_at_[static_cast<std::size_t>(i)] = external_.at(p_.x[static_cast<std::size_t>(i)], time_); });
  }
  contacts_.set_external_field(e, local ? &external_at_ : nullptr);
  const ContactStats stats = contacts_.compute(p_, list_, domain_, walls_, wall_states_, dt_);
  // body forces: gravity along -z, and q E on each charge
  const double g = sc_.gravity;
  const bool with_field = solver_ != nullptr;
  for_each_index(n, [&](std::int64_t ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    p_.f[i].z -= p_.mass[i] * g;
    const Vec3 ext = local ? external_at_[i] : e;
    p_.f[i] += p_.charge[i] * (with_field ? ext + p_.efield[i] : ext);
  });

  if (stats.max_overlap_ratio > sc_.max_overlap) {
    const auto i = static_cast<std::size_t>(stats.worst_particle);
    throw Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} at ({:.4g}, {:.4g}, {:.4g}) m overlaps by "
                            "{:.1f} % of its radius (limit simulation.max_overlap = {:.1f} %). The step dt = {:.3g} s "
                            "is too large for the impact speeds here, or the modulus too soft: halve simulation.dt",
                            time_, steps_, p_.id[i], p_.x[i].x, p_.x[i].y, p_.x[i].z, 100 * stats.max_overlap_ratio,
                            100 * sc_.max_overlap, dt_),
                sc_.place_of("simulation.dt"), "simulation.dt");
  }
  if (stats.through_wall_particle >= 0) {
    const auto i = static_cast<std::size_t>(stats.through_wall_particle);
    throw Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} passed through wall '{}' (centre at "
                            "({:.4g}, {:.4g}, {:.4g}) m, behind the wall). Halve simulation.dt",
                            time_, steps_, p_.id[i], walls_[static_cast<std::size_t>(stats.through_wall)].name, p_.x[i].x,
                            p_.x[i].y, p_.x[i].z),
                sc_.place_of("simulation.dt"), "simulation.dt");
  }
}

void Simulation::check_particles() const {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 &x = p_.x[i], &v = p_.v[i];
    if (!std::isfinite(x.x + x.y + x.z + v.x + v.y + v.z + p_.w[i].x + p_.w[i].y + p_.w[i].z))
      throw Error(fmt::format("unstable at t = {:.6g} s (step {}): particle {} has a non-finite position or velocity; "
                              "halve simulation.dt",
                              time_, steps_, p_.id[i]),
                  sc_.place_of("simulation.dt"), "simulation.dt");
    bool outside = !(x.z >= lost_below_ && x.z <= lost_above_);
    for (int k = 0; k < 2; ++k)  // sideways, where no period brings it back
      outside = outside || (!domain_.periodic[k] && !(x[k] >= lost_lo_[k] && x[k] <= lost_hi_[k]));
    if (outside)
      throw Error(fmt::format("particle {} left the container at t = {:.6g} s (step {}): now at ({:.4g}, {:.4g}, {:.4g}) m. "
                              "If it was thrown out, close the top or lower the vibration; else halve simulation.dt",
                              p_.id[i], time_, steps_, x.x, x.y, x.z),
                  sc_.place_of("simulation.dt"), "simulation.dt");
  }
}

void Simulation::step() {
  half_kick(p_, dt_);
  drift(p_, dt_);
  time_ += dt_;
  update_walls();
  if (list_.needs_rebuild(p_)) {
    check_particles();
    list_.build(p_, domain_);
  }
  compute_forces();
  if (relaxing_) relax_charges();
  if (sc_.charging.enabled) check_charges();
  half_kick(p_, dt_);
  ++steps_;
}

void Simulation::check_charges() const {
  // A grain whose own surface field passes 1 GV/m (300 times air breakdown) has a charge no
  // grain can hold: the exchange ran away.
  constexpr double kLimit = 1e9;
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  std::int64_t bad = -1;
  for (std::int64_t ii = 0; ii < n && bad < 0; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    if (!(std::fabs(p_.charge[i]) * kCoulomb <= kLimit * p_.radius[i] * p_.radius[i])) bad = ii;
  }
  if (bad < 0) return;
  const auto i = static_cast<std::size_t>(bad);
  throw Error(fmt::format("runaway charge at t = {:.6g} s (step {}): particle {} holds {:.3g} C, a surface field of "
                          "{:.3g} V/m, past 1e9 V/m. Lower charging.speedup (now {:g}) or the uniform field, or "
                          "raise charging.cutoff_distance",
                          time_, steps_, p_.id[i], p_.charge[i],
                          std::fabs(p_.charge[i]) * kCoulomb / (p_.radius[i] * p_.radius[i]), sc_.charging.speedup),
              sc_.place_of("charging.speedup"), "charging.speedup");
}

void Simulation::relax_charges() {
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  for_each_index(n, [&](std::int64_t ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const double q = p_.charge[i];
    const double kept = q * relax_factor_[static_cast<std::size_t>(p_.material[i])];
    p_.charge_sent_to_ground[i] += q - kept;
    p_.charge[i] = kept;
  });
}

double Simulation::total_charge() const {
  double sum = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) sum += p_.charge[i] + p_.charge_sent_to_ground[i];
  for (std::size_t w = 0; w < walls_.size(); ++w) sum += contacts_.wall_charge(w);
  return sum;
}

void Simulation::check_charge_conservation() const {
  double scale = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) scale += std::fabs(p_.charge[i]) + std::fabs(p_.charge_sent_to_ground[i]);
  for (std::size_t w = 0; w < walls_.size(); ++w) scale += std::fabs(contacts_.wall_charge(w));
  const double drift = total_charge() - initial_charge_;
  if (std::fabs(drift) > 1e-12 * scale + 1e-30)
    throw Error(fmt::format("charge is not conserved at t = {:.6g} s: particles, walls and ground hold {:.6g} C, "
                            "{:.3g} C more than at the start (scale {:.3g} C). This is a bug: please report it "
                            "with the scenario",
                            time_, total_charge(), drift, scale));
}

void Simulation::settle(double duration) {
  // the bed comes to rest with the container still and no charge exchanged
  container_moving_ = false;
  contacts_.set_charging(false);
  const double t0 = time_;
  update_walls();
  const auto n = static_cast<std::int64_t>(std::ceil(duration / dt_ - 1e-9));
  for (std::int64_t s = 0; s < n; ++s) step();
  check_particles();
  time_ = t0;
  steps_ = 0;
  container_moving_ = true;
  contacts_.set_charging(true);
  contacts_.reset_collisions();  // count from time zero
  update_walls();
  compute_forces();
}

Observables Simulation::observe() const {
  Observables o;
  o.time = time_;
  double mass = 0, mz = 0;
  o.top_height = -1e300;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    o.ke_translational += 0.5 * p_.mass[i] * norm2(p_.v[i]);
    o.ke_rotational += 0.5 * p_.inertia[i] * norm2(p_.w[i]);
    mass += p_.mass[i];
    mz += p_.mass[i] * p_.x[i].z;
    o.top_height = std::max(o.top_height, p_.x[i].z + p_.radius[i]);
  }
  o.com_height = mass > 0 ? mz / mass : 0;
  if (p_.size() == 0) o.top_height = 0;
  for (const auto &h : list_.history_) o.contacts_particle += h.area > 0;
  o.contacts_wall = contacts_.contacts_with_walls();
  o.container_offset = motion_.offset(time_);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    o.wall_normal_force.push_back(0.0 - dot(contacts_.wall_force(w), walls_[w].normal) + 0.0);
    o.wall_charge.push_back(contacts_.wall_charge(w) + 0.0);
  }
  for (std::size_t i = 0; i < p_.size(); ++i) {
    o.particle_charge += p_.charge[i];
    o.charge_to_ground += p_.charge_sent_to_ground[i];
    // the surface field of a grain from its own charge, plus the uniform field
    const Vec3 around = external_.at(p_.x[i], time_) + (solver_ ? p_.efield[i] : Vec3{});
    o.max_surface_field = std::max(o.max_surface_field,
                                   std::fabs(p_.charge[i]) * kCoulomb / (p_.radius[i] * p_.radius[i]) + norm(around));
  }
  o.field_energy = field_energy_;
  return o;
}

}  // namespace tribo
