// The field of the particles' charges in a Simulation: refreshing it (under MPI from the
// charges gathered in id order), the mesh's grid following the bed's top, and the report
// of the solver's choices.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "field/image_order.hpp"
#include "field/mesh_solver.hpp"
#include "run/simulation.hpp"

namespace tribo {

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

}  // namespace tribo
