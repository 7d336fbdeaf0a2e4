#include "contact/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "contact/laws/hertz_mindlin.hpp"
#include "core/parallel.hpp"

namespace tribo {

void ContactForces::resize_walls(std::size_t n_particles, std::size_t n_walls) {
  n_particles_ = n_particles;
  n_walls_ = n_walls;
  wall_history_.assign(n_particles * n_walls, ContactHistory{});
  wall_force_.assign(n_particles * n_walls, Vec3{});
}

template <typename Law>
void ContactForces::pairs(Particles &p, NeighborList &list, const Domain &domain, double dt, ContactStats &stats) {
  const std::int64_t npairs = static_cast<std::int64_t>(list.pair_count());
  result_.resize(static_cast<std::size_t>(npairs));
  const PairTable &table = *pairs_;
  double worst = 0;
  std::int64_t worst_k = -1;
#pragma omp parallel if (npairs > kParallelMin)
  {
    double my_worst = 0;
    std::int64_t my_k = -1;
#pragma omp for schedule(static)
    for (std::int64_t kk = 0; kk < npairs; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      const std::size_t i = static_cast<std::size_t>(list.owner_[k]);
      const std::size_t j = static_cast<std::size_t>(list.partner_[k]);
      ContactHistory &h = list.history_[k];
      const Vec3 d = domain.minimum_image(p.x[i] - p.x[j]);
      const double r2 = norm2(d);
      const double rsum = p.radius[i] + p.radius[j];
      if (r2 >= rsum * rsum) {
        h = ContactHistory{};
        result_[k] = PairResult{};
        continue;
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
      const ContactForce cf = Law::force(table(p.material[i], p.material[j]), g, h, dt);
      const Vec3 c = cross(n, cf.tangential);
      result_[k] = PairResult{cf.force, -li * c + cf.rolling, -lj * c - cf.rolling};
      h.area = std::numbers::pi * g.r_star * delta;
      h.area_peak = std::max(h.area_peak, h.area);
      const double ratio = delta / std::min(p.radius[i], p.radius[j]);
      if (ratio > my_worst) { my_worst = ratio; my_k = kk; }
    }
#pragma omp critical
    if (my_worst > worst || (my_worst == worst && my_k >= 0 && (worst_k < 0 || my_k < worst_k))) {
      worst = my_worst;
      worst_k = my_k;
    }
  }
  stats.max_overlap_ratio = worst;
  stats.worst_particle = worst_k >= 0 ? list.owner_[static_cast<std::size_t>(worst_k)] : -1;
}

template <typename Law>
void ContactForces::particles_and_walls(Particles &p, const NeighborList &list, const std::vector<Wall> &walls,
                                        const std::vector<WallState> &ws, double dt, ContactStats &stats) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const PairTable &table = *pairs_;
  const std::size_t nw = walls.size();
  double worst = stats.max_overlap_ratio;
  std::int64_t worst_i = stats.worst_particle;
  std::int64_t behind = -1;
  int behind_wall = -1;
#pragma omp parallel if (n > kParallelMin)
  {
    double my_worst = 0;
    std::int64_t my_i = -1, my_behind = -1;
    int my_behind_wall = -1;
#pragma omp for schedule(static)
    for (std::int64_t ii = 0; ii < n; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      Vec3 f, t;
      for (std::int64_t k = list.first_[i]; k < list.first_[i + 1]; ++k) {
        f += result_[static_cast<std::size_t>(k)].f;
        t += result_[static_cast<std::size_t>(k)].ti;
      }
      for (std::int64_t m = list.by_partner_first_[i]; m < list.by_partner_first_[i + 1]; ++m) {
        const auto &r = result_[static_cast<std::size_t>(list.by_partner_[static_cast<std::size_t>(m)])];
        f -= r.f;
        t += r.tj;
      }
      for (std::size_t w = 0; w < nw; ++w) {
        const std::size_t slot = w * n_particles_ + i;
        ContactHistory &h = wall_history_[slot];
        const Vec3 nrm = walls[w].normal;
        const double dist = dot(p.x[i] - ws[w].point, nrm);
        const double ri = p.radius[i];
        if (dist >= ri) {
          if (h.area != 0) h = ContactHistory{};
          wall_force_[slot] = Vec3{};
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
        const ContactForce cf = Law::force(table(p.material[i], walls[w].material), g, h, dt);
        f += cf.force;
        t += -dist * cross(nrm, cf.tangential) + cf.rolling;
        wall_force_[slot] = cf.force;
        h.area = std::numbers::pi * ri * delta;
        h.area_peak = std::max(h.area_peak, h.area);
        if (delta / ri > my_worst) { my_worst = delta / ri; my_i = ii; }
      }
      p.f[i] = f;
      p.t[i] = t;
    }
#pragma omp critical
    {
      if (my_worst > worst) { worst = my_worst; worst_i = my_i; }
      if (my_behind >= 0 && (behind < 0 || my_behind < behind)) { behind = my_behind; behind_wall = my_behind_wall; }
    }
  }
  stats.max_overlap_ratio = worst;
  stats.worst_particle = worst_i;
  stats.through_wall_particle = behind;
  stats.through_wall = behind_wall;
}

ContactStats ContactForces::compute(Particles &p, NeighborList &list, const Domain &domain,
                                    const std::vector<Wall> &walls, const std::vector<WallState> &wall_states,
                                    double dt) {
  if (n_particles_ != p.size() || n_walls_ != walls.size()) resize_walls(p.size(), walls.size());
  ContactStats stats;
  if (model_ == ContactModel::Linear) {
    pairs<LinearSpringDashpot>(p, list, domain, dt, stats);
    particles_and_walls<LinearSpringDashpot>(p, list, walls, wall_states, dt, stats);
  } else {
    pairs<HertzMindlin>(p, list, domain, dt, stats);
    particles_and_walls<HertzMindlin>(p, list, walls, wall_states, dt, stats);
  }
  return stats;
}

Vec3 ContactForces::wall_force(std::size_t w) const {
  Vec3 sum;
  for (std::size_t i = 0; i < n_particles_; ++i) sum -= wall_force_[w * n_particles_ + i];
  return sum;
}

std::int64_t ContactForces::contacts_with_walls() const {
  std::int64_t c = 0;
  for (const auto &h : wall_history_) c += h.area > 0;
  return c;
}

}  // namespace tribo
