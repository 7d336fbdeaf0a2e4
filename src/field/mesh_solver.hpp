// Particle-particle particle-mesh field (docs/model.md section 5, solver "mesh").
//
// Split 1/r = erf(alpha r)/r + erfc(alpha r)/r. The smooth part: each charge is
// spread on a grid as a Gaussian of variance s^2 = 1/(4 alpha^2) and the field
// gathered with the gradient of a second one; the two together make the Gaussian
// whose potential is erf(alpha r)/r. Poisson's equation is
// solved spectrally with the box's boundary conditions per axis:
//   periodic                        FFT (FFTW r2hc)
//   two conducting faces            phi = 0 on both: DST-I (FFTW RODFT00)
//   conducting floor, open top      phi = 0 below, dphi/dn = 0 far above: DST-III (RODFT01)
//   no conducting face              faces moved out by a padding and grounded: DST-I
// The short part, erfc, is summed exactly within the cut-off r_c,
// with the images of the neighbours in the conducting faces nearby.
#pragma once
#include <memory>

#include "field/field_solver.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

struct MeshParameters {
  double cutoff = 0;  // r_c (m)
  double alpha = 0;   // splitting (1/m)
  double spacing = 0; // grid spacing h (m)
  int order = 5;      // B-spline assignment order (nodes per axis)
  int nodes[3] = {0, 0, 0};
  double padding = 0; // how far open faces are moved out (m)
  bool free_space = false;  // open faces in free space (no axis periodic or between two conducting faces)
  // an axis padded at both ends (no conducting face) with the other two periodic, or -1: the
  // grounded padded faces would split a net charge's uniform field by where it sits, so the
  // uniform mode along it is put back to the open one
  int open_axis = -1;
  // z runs up from a conducting floor to an open or insulating top moved out by the padding:
  // the grid need only reach the highest particle (Simulation::follow_particles_top)
  bool top_follows = false;
  double cover = 0;  // the height above the floor the grid covers before the padding (m)
};

class Comm;
// The container's mesh solver; field.cutoff 0 takes default_cutoff() for `count`
// particles of total volume `particle_volume` (m^3, every rank's) and the largest
// radius. With a Comm of several ranks the grid is shared between them (each its planes).
// A cover > 0 stops the grid of a floor-to-open-top axis that far above the floor (then the
// padding), where the box's height would; a cutoff > 0 is taken as it is.
std::unique_ptr<FieldSolver> make_mesh_solver(const Scenario &sc, double max_radius, MeshParameters *chosen = nullptr,
                                              const Comm *comm = nullptr, std::size_t count = 0,
                                              double particle_volume = 0, double cover = 0, double cutoff = 0);
// How high above the floor the grid of an axis up from a conducting floor reaches for particles up
// to `top` above it, in a box `height` tall: the next sixteenth of the height (the whole height at most).
double mesh_cover(double top, double height);
// The cut-off, between 5 and 16 largest radii, that makes an evaluation cheapest by
// a cost model of the short-range sum against the grid (mesh_solver.cpp): it depends
// on the scenario and the particles' count and volume only, the same on every rank
// and on a resumed run. The accuracy does not depend on it.
double default_cutoff(const Scenario &sc, double max_radius, std::size_t count, double particle_volume);

}  // namespace tribo
