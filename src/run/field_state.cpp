#include "run/field_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tribo {

void FieldState::cover(double cover, std::unique_ptr<FieldSolver> &solver, const Scenario &sc, const Comm &comm,
                       bool gradient) {
  if (!spare_mesh_ || spare_parameters_.cover != cover) {
    spare_mesh_ = make_mesh_solver(sc, 0, &spare_parameters_, &comm, 0, 0, cover, mesh->cutoff);
    spare_mesh_->want_gradient(gradient);
  }
  std::swap(solver, spare_mesh_);
  std::swap(*mesh, spare_parameters_);
}

// So that every sum runs as on one process, the charges come in id order.
void FieldState::gather(FieldSolver &solver, const Particles &p, std::size_t n_owned, const Comm &comm,
                        const Decomposition &decomp, const Domain &domain, double ghost_reach, double skin) {
  struct Charge {
    std::int64_t id;
    Vec3 x;
    double q;
  };
  std::vector<Charge> mine(n_owned);
  double largest = 0;
  for (std::size_t i = 0; i < n_owned; ++i) {
    mine[i] = {p.id[i], p.x[i], p.charge[i]};
    largest = std::max(largest, std::fabs(p.charge[i]));
  }
  std::vector<Charge> all;
  if (const double reach = solver.reach(); reach > 0) {
    // the solver needs only the charges near this rank's particles: each rank sends
    // its own within reach (plus the ghosts' reach) of another's region
    const double margin = reach + ghost_reach + skin;
    std::vector<std::vector<unsigned char>> send(static_cast<std::size_t>(comm.size()));
    for (std::size_t i = 0; i < n_owned; ++i)
      for (int r = 0; r < comm.size(); ++r)
        if (r != comm.rank() && decomp.distance(p.x[i], r, domain) < margin) {
          auto &out = send[static_cast<std::size_t>(r)];
          const auto *b = reinterpret_cast<const unsigned char *>(&mine[i]);
          out.insert(out.end(), b, b + sizeof(Charge));
        }
    all = mine;
    for (const auto &in : comm.all_to_all(send))
      for (std::size_t at = 0; at + sizeof(Charge) <= in.size(); at += sizeof(Charge)) {
        Charge c;
        std::memcpy(&c, in.data() + at, sizeof c);
        all.push_back(c);
      }
    solver.set_totals(static_cast<std::size_t>(comm.sum(static_cast<std::int64_t>(n_owned))), comm.max(largest));
  } else {
    all = comm.all_gather(mine);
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
  owned_.resize(n_owned);
  local_.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    local_[i] = static_cast<std::size_t>(std::lower_bound(all_.id.begin(), all_.id.end(), p.id[i]) - all_.id.begin());
    if (i < n_owned) owned_[i] = local_[i];
  }
}

void FieldState::near_part(FieldSolver &solver, const std::vector<ConductingPlane> &planes, Particles &p) {
  far_all_.assign(all_.size(), Vec3{});
  for (std::size_t i = 0; i < p.size(); ++i) far_all_[local_[i]] = p.efield_far[i];
  solver.near_part(all_, local_, planes, far_all_, all_field_);
  for (std::size_t i = 0; i < p.size(); ++i) p.efield[i] = all_field_[local_[i]];
  copy_gradient(solver, p);
}

double FieldState::compute(FieldSolver &solver, const std::vector<ConductingPlane> &planes, Particles &p,
                           const Comm &comm) {
  const double my_energy = solver.compute_part(all_, owned_, local_, planes, all_field_);
  for (std::size_t i = 0; i < p.size(); ++i) p.efield[i] = all_field_[local_[i]];
  copy_gradient(solver, p);
  if (const auto *far = solver.far_part())
    for (std::size_t i = 0; i < p.size(); ++i) p.efield_far[i] = (*far)[local_[i]];
  // the energy, summed in rank order (to round-off of the one-process sum)
  double energy = 0;
  for (double e : comm.all_gather(std::vector<double>{my_energy})) energy += e;
  return energy;
}

void FieldState::copy_gradient(const FieldSolver &solver, Particles &p) const {
  const auto *grad = solver.gradient();
  if (!grad) return;
  for (std::size_t i = 0; i < p.size(); ++i) p.efield_grad[i] = (*grad)[local_[i]];
}

}  // namespace tribo
