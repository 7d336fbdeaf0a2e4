#include "contact/contact_forces.hpp"

#include <algorithm>
#include <cmath>


#include "contact/laws/hertz_mindlin.hpp"
#include "core/parallel.hpp"

namespace tribo {

void CollisionCounts::resize(int ns, int nw) {
  n_species = ns;
  n_walls = nw;
  const std::size_t n = static_cast<std::size_t>(ns * ns + ns * nw);
  started.assign(n, 0);
  ended.assign(n, 0);
  peak_area_sum.assign(n, 0);
}

void CollisionCounts::add(const CollisionCounts &o) {
  for (std::size_t k = 0; k < started.size(); ++k) {
    started[k] += o.started[k];
    ended[k] += o.ended[k];
    peak_area_sum[k] += o.peak_area_sum[k];
  }
}

namespace {

std::int64_t area_units(double a) { return std::llround(a / CollisionCounts::kAreaUnit); }

}  // namespace

void ContactForces::configure(ContactModel model, const PairTable *pairs, ChargingSetup charging, int n_species) {
  model_ = model;
  pairs_ = pairs;
  charging_ = charging;
  charging_allowed_ = charging.enabled;
  n_species_ = std::max(1, n_species);
}

void ContactForces::resize_walls(std::size_t n_particles, std::size_t n_walls) {
  n_particles_ = n_particles;
  n_walls_ = n_walls;
  wall_slots_.assign(n_particles * n_walls, WallSlot{});
  collisions_.resize(n_species_, static_cast<int>(n_walls));
}

template <typename Law, bool Charging>
void ContactForces::pairs(Particles &p, NeighborList &list, const Domain &domain, double dt, ContactStats &stats) {
  const std::int64_t npairs = static_cast<std::int64_t>(list.pair_count());
  result_.resize(static_cast<std::size_t>(npairs));
  const PairTable &table = *pairs_;
  const ChargingLaw law = charging_.law;
  const Vec3 e_uniform = charging_.external_field;
  const Vec3 *e_local = charging_.external_at ? charging_.external_at->data() : nullptr;
  const bool particle_field = charging_.particle_field;
  const std::size_t n_owned = list.owned();
  const int used = for_each_range(npairs, [&](std::int64_t begin, std::int64_t end, int thread) {
    CollisionCounts &mine = per_thread_[static_cast<std::size_t>(thread)];
    double my_worst = 0;
    std::int64_t my_k = -1;
    for (std::int64_t kk = begin; kk < end; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      const std::size_t i = static_cast<std::size_t>(list.owner_[k]);
      const std::size_t j = static_cast<std::size_t>(list.partner_[k]);
      // a pair is computed, and its collision counted, by the rank that owns its lower-id member
      if (i >= n_owned) continue;  // its result comes from there
      CollisionCounts &counts = mine;
      ContactHistory &h = list.history_[k];
      const Vec3 d = domain.minimum_image(p.x[i] - p.x[j]);
      const double r2 = norm2(d);
      const double rsum = p.radius[i] + p.radius[j];
      if (r2 >= rsum * rsum) {
        double dq = 0;
        if (h.area > 0) {  // the contact ended this step
          const int type = counts.pair_type(p.species[i], p.species[j]);
          ++counts.ended[static_cast<std::size_t>(type)];
          counts.peak_area_sum[static_cast<std::size_t>(type)] += area_units(h.area_peak);
          if constexpr (Charging) {
            if (law.rule == TransferRule::Reversible) {  // the area shrinks to zero: give back
              const Vec3 n = d * (1.0 / std::sqrt(r2));
              const double e_n = dot(e_uniform, n) + kCoulomb * (p.charge[j] / (p.radius[j] * p.radius[j]) -
                                                                 p.charge[i] / (p.radius[i] * p.radius[i]));
              dq = law.exchanged(-h.area, p.work_function[i], p.work_function[j], e_n);
            }
          }
          h = ContactHistory{};
        }
        result_[k] = PairResult{{}, {}, {}, dq};
        continue;  // (a pair never in contact keeps its zero history untouched)
      }
      const double r = std::sqrt(r2);
      const Vec3 n = d * (1.0 / r);
      const double delta = rsum - r;
      const double li = p.radius[i] - 0.5 * delta, lj = p.radius[j] - 0.5 * delta;
      ContactGeometry g;
      g.delta = delta;
      g.n = n;
      g.v_rel = p.v[i] - p.v[j] - cross(li * p.w[i] + lj * p.w[j], n);
      g.w_rel = p.w[i] - p.w[j];
      g.r_star = p.radius[i] * p.radius[j] / rsum;
      g.m_star = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
      const PairMaterial &pm = table(p.material[i], p.material[j]);
      const ContactForce cf = Law::force(pm, g, h, dt);
      const Vec3 c = cross(n, cf.tangential);

      const double area = pm.area_factor * pair_contact_area(law.area, g.r_star, delta, r, p.radius[i], p.radius[j]);
      if (h.area == 0) ++counts.started[static_cast<std::size_t>(counts.pair_type(p.species[i], p.species[j]))];
      double dq = 0;
      if constexpr (Charging) {
        const double grow = law.effective_growth(area, h.area, h.area_peak);
        if (grow != 0) {
          // field at the contact point: external (the mean of the two centres' where it varies), plus the
          // pair's own charges at their centres
          const Vec3 e_ext = e_local ? 0.5 * (e_local[i] + e_local[j]) : e_uniform;
          double e_n = dot(e_ext, n) + kCoulomb * (p.charge[j] / (lj * lj) - p.charge[i] / (li * li));
          if (particle_field) {
            // the other charges' field at the contact point: the mean of the two centres' fields,
            // each without the partner's own contribution (k q n / r^2)
            const Vec3 others = 0.5 * (p.efield[i] + p.efield[j]) + (0.5 * kCoulomb * (p.charge[i] - p.charge[j]) / r2) * n;
            e_n += dot(others, n);
          }
          dq = law.exchanged(grow, p.work_function[i], p.work_function[j], e_n);
        }
      }
      h.area = area;
      h.area_peak = std::max(h.area_peak, area);
      result_[k] = PairResult{cf.force, -li * c + cf.rolling, -lj * c - cf.rolling, dq};
      const double ratio = delta / std::min(p.radius[i], p.radius[j]);
      if (ratio > my_worst) { my_worst = ratio; my_k = kk; }
    }
    scratch_[static_cast<std::size_t>(thread)] = {my_worst, my_k, -1, -1};
  });
  // merged in thread order: the largest overlap, the first pair that has it
  double worst = 0;
  std::int64_t worst_k = -1;
  for (int t = 0; t < used; ++t)
    if (scratch_[static_cast<std::size_t>(t)].worst > worst) {
      worst = scratch_[static_cast<std::size_t>(t)].worst;
      worst_k = scratch_[static_cast<std::size_t>(t)].worst_index;
    }
  stats.max_overlap_ratio = worst;
  stats.worst_particle = worst_k >= 0 ? list.owner_[static_cast<std::size_t>(worst_k)] : -1;
}

template <typename Law, bool Charging>
void ContactForces::particles_and_walls(Particles &p, const NeighborList &list, const std::vector<Wall> &walls,
                                        const std::vector<WallState> &ws, double dt, ContactStats &stats) {
  const std::int64_t n = static_cast<std::int64_t>(list.owned());
  const PairTable &table = *pairs_;
  const ChargingLaw law = charging_.law;
  const Vec3 e_uniform = charging_.external_field;
  const Vec3 *e_local = charging_.external_at ? charging_.external_at->data() : nullptr;
  const bool particle_field = charging_.particle_field;
  const std::size_t nw = walls.size();
  const int used = for_each_range(n, [&](std::int64_t begin, std::int64_t end, int thread) {
    CollisionCounts &counts = per_thread_[static_cast<std::size_t>(thread)];
    double my_worst = 0;
    std::int64_t my_i = -1, my_behind = -1;
    int my_behind_wall = -1;
    for (std::int64_t ii = begin; ii < end; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const double q_i = p.charge[i];  // the field at a contact is the one of the step before
      Vec3 f, t;
      double dq = 0;
      for (std::int64_t k = list.first_[i]; k < list.first_[i + 1]; ++k) {
        const auto &r = result_[static_cast<std::size_t>(k)];
        f += r.f;
        t += r.ti;
        dq += r.dq;
      }
      for (std::int64_t m = list.by_partner_first_[i]; m < list.by_partner_first_[i + 1]; ++m) {
        const auto &r = result_[static_cast<std::size_t>(list.by_partner_[static_cast<std::size_t>(m)])];
        f -= r.f;
        t += r.tj;
        dq -= r.dq;
      }
      for (std::size_t w = 0; w < nw; ++w) {
        WallSlot &slot = wall_slots_[i * nw + w];
        ContactHistory &h = slot.h;
        const Vec3 nrm = walls[w].normal;
        const double dist = dot(p.x[i] - ws[w].point, nrm);
        const double ri = p.radius[i];
        const WallElectrical kind = walls[w].electrical;
        if (dist >= ri) {
          if (h.area != 0) {
            const int type = counts.wall_type(p.species[i], static_cast<int>(w));
            ++counts.ended[static_cast<std::size_t>(type)];
            counts.peak_area_sum[static_cast<std::size_t>(type)] += area_units(h.area_peak);
            if constexpr (Charging) {
              if (law.rule == TransferRule::Reversible && kind != WallElectrical::Inert) {
                const double own = kCoulomb * q_i / (ri * ri) * (kind == WallElectrical::Grounded ? 2.0 : 1.0);
                const double dqw = law.exchanged(-h.area, p.work_function[i],
                                                 table.work_function[static_cast<std::size_t>(walls[w].material)],
                                                 dot(e_uniform, nrm) - own);
                dq += dqw;
                slot.charge -= dqw;
              }
            }
            h = ContactHistory{};
          }
          slot.force = Vec3{};
          continue;
        }
        if (dist < 0 && my_behind < 0 && walls[w].container_face) { my_behind = ii; my_behind_wall = static_cast<int>(w); }
        const double delta = ri - dist;
        ContactGeometry g;
        g.delta = delta;
        g.n = nrm;
        g.v_rel = p.v[i] - ws[w].velocity - dist * cross(p.w[i], nrm);
        g.w_rel = p.w[i];
        g.r_star = ri;
        g.m_star = p.mass[i];
        const PairMaterial &pm = table(p.material[i], walls[w].material);
        const ContactForce cf = Law::force(pm, g, h, dt);
        f += cf.force;
        t += -dist * cross(nrm, cf.tangential) + cf.rolling;
        slot.force = cf.force;
        const double area = pm.area_factor * wall_contact_area(law.area, ri, delta, dist);
        if (h.area == 0) ++counts.started[static_cast<std::size_t>(counts.wall_type(p.species[i], static_cast<int>(w)))];
        if constexpr (Charging) {
          const double grow = law.effective_growth(area, h.area, h.area_peak);
          if (grow != 0 && kind != WallElectrical::Inert) {
            // the particle's own charge at the contact point, and its image in a grounded wall
            const double own = kCoulomb * q_i / (dist * dist) * (kind == WallElectrical::Grounded ? 2.0 : 1.0);
            double e_n = dot(e_local ? e_local[i] : e_uniform, nrm) - own;
            if (particle_field) {
              // the other charges at the centre, less this wall's image of the particle (counted in `own`)
              const double image = walls[w].imaged ? kCoulomb * q_i / (4 * dist * dist) : 0.0;
              e_n += dot(p.efield[i], nrm) + image;
            }
            const double dqw = law.exchanged(grow, p.work_function[i],
                                             table.work_function[static_cast<std::size_t>(walls[w].material)], e_n);
            dq += dqw;
            slot.charge -= dqw;
          }
        }
        h.area = area;
        h.area_peak = std::max(h.area_peak, area);
        if (delta / ri > my_worst) { my_worst = delta / ri; my_i = ii; }
      }
      p.f[i] = f;
      p.t[i] = t;
      if constexpr (Charging) p.charge[i] = q_i + dq;
    }
    scratch_[static_cast<std::size_t>(thread)] = {my_worst, my_i, my_behind, my_behind_wall};
  });
  double worst = stats.max_overlap_ratio;
  std::int64_t worst_i = stats.worst_particle;
  std::int64_t behind = -1;
  int behind_wall = -1;
  for (int t = 0; t < used; ++t) {
    const Scratch &sc = scratch_[static_cast<std::size_t>(t)];
    if (sc.worst > worst) { worst = sc.worst; worst_i = sc.worst_index; }
    if (sc.behind >= 0 && behind < 0) { behind = sc.behind; behind_wall = sc.behind_wall; }
  }
  stats.max_overlap_ratio = worst;
  stats.worst_particle = worst_i;
  stats.through_wall_particle = behind;
  stats.through_wall = behind_wall;
}

template <typename Law>
ContactStats ContactForces::run(Particles &p, NeighborList &list, const Domain &domain, const std::vector<Wall> &walls,
                                const std::vector<WallState> &ws, double dt) {
  ContactStats stats;
  if (charging_.enabled) {
    pairs<Law, true>(p, list, domain, dt, stats);
    if (exchange_results_) exchange_results_(result_);
    particles_and_walls<Law, true>(p, list, walls, ws, dt, stats);
  } else {
    pairs<Law, false>(p, list, domain, dt, stats);
    if (exchange_results_) exchange_results_(result_);
    particles_and_walls<Law, false>(p, list, walls, ws, dt, stats);
  }
  return stats;
}

ContactStats ContactForces::compute(Particles &p, NeighborList &list, const Domain &domain,
                                    const std::vector<Wall> &walls, const std::vector<WallState> &wall_states,
                                    double dt) {
  if (n_particles_ != list.owned() || n_walls_ != walls.size())
    throw Error("bug: the wall contacts do not match the owned particles");
  const std::size_t threads = static_cast<std::size_t>(omp_get_max_threads());
  if (per_thread_.size() != threads) per_thread_.resize(threads);
  scratch_.resize(threads);
  for (auto &c : per_thread_)
    if (c.started.size() != collisions_.started.size()) c.resize(collisions_.n_species, collisions_.n_walls);
  const ContactStats stats = model_ == ContactModel::Linear
                                 ? run<LinearSpringDashpot>(p, list, domain, walls, wall_states, dt)
                                 : run<HertzMindlin>(p, list, domain, walls, wall_states, dt);
  // integer counts: the sum is the same in any order
  for (auto &c : per_thread_) {
    collisions_.add(c);
    c.resize(collisions_.n_species, collisions_.n_walls);
  }
  return stats;
}

void ContactForces::set_collisions(const CollisionCounts &c) {
  if (c.started.size() != collisions_.started.size() || c.ended.size() != collisions_.started.size() ||
      c.peak_area_sum.size() != collisions_.started.size())
    throw Error("the checkpoint's collision counts do not match its species and walls (damaged file)");
  for (std::size_t k = 0; k < c.started.size(); ++k)
    if (c.started[k] < 0 || c.ended[k] < 0 || c.peak_area_sum[k] < 0)
      throw Error("the checkpoint's collision counts hold impossible values (damaged file)");
  collisions_.started = c.started;
  collisions_.ended = c.ended;
  collisions_.peak_area_sum = c.peak_area_sum;
}

double ContactForces::wall_charge(std::size_t w) const {
  double sum = 0;
  for (std::size_t i = 0; i < n_particles_; ++i) sum += wall_slots_[i * n_walls_ + w].charge;
  return sum;
}

void ContactForces::set_wall_slots(std::vector<WallSlot> slots) {
  if (slots.size() != n_particles_ * n_walls_) throw Error("bug: wall contacts for the wrong number of particles");
  wall_slots_ = std::move(slots);
}

void ContactForces::set_owned(std::size_t n_owned, std::vector<WallSlot> slots) {
  n_particles_ = n_owned;
  set_wall_slots(std::move(slots));
}

}  // namespace tribo
