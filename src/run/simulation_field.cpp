// The field of the particles' charges in a Simulation: the solver the scenario asks for,
// each refresh (under MPI from the charges gathered in id order, FieldState), the mesh's
// grid following the bed's top, and the report of the solver's choices.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "field/conductors.hpp"
#include "field/image_order.hpp"
#include "field/mesh_solver.hpp"
#include "run/simulation.hpp"

namespace tribo {

void Simulation::make_field_solver(double rmax) {
  choose_imaged_walls(sc_, walls_);  // (refuses conductors the solver cannot hold, before it is made)
  const auto &c = sc_.container;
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
    field_.mesh.emplace();
    solver_ = make_mesh_solver(sc_, rmax, &*field_.mesh, &comm_, p_.size(), volume);  // under MPI each rank holds its planes
  }
  if (solver_) solver_->want_gradient(field_gradient_);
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
  if (cover == field_.mesh->cover) return;
  field_.cover(cover, solver_, sc_, comm_, field_gradient_);
}

void Simulation::update_field(bool near_only) {
  // the conducting faces where they are now: the images move with the container
  planes_.clear();
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].imaged) planes_.push_back({wall_states_[w].point, walls_[w].normal});
  if (!near_only && field_.mesh && field_.mesh->top_follows) follow_particles_top();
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
  field_.gather(*solver_, p_, n_owned_, comm_, decomp_, domain_, reach_, list_.skin());
  if (near_only) field_.near_part(*solver_, planes_, p_);
  else field_energy_ = field_.compute(*solver_, planes_, p_, comm_);
}

std::vector<ConductingPlane> Simulation::rest_planes() const {
  std::vector<ConductingPlane> planes;
  for (const Wall &w : walls_)
    if (w.imaged) planes.push_back({w.point, w.normal});
  return planes;
}

std::string Simulation::field_report(std::int64_t particles) const {
  if (!solver_) return {};
  return refresh_.describe() + direct_report(particles);
}

std::string Simulation::direct_report(std::int64_t particles) const {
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
                       "a second; {}): lower field.image_order, or use field.solver = \"mesh\"\n",
                       terms, terms / 1e9,
                       refresh_.fixed() ? fmt::format("field.update_interval = {}", refresh_.interval())
                                        : std::string("refreshed when due"));
  return out;
}

void Simulation::prepare_grid_output() {
  if (solver_) solver_->gather_grid();
}

}  // namespace tribo
