// The internal numbering of a bed read from a file. The ids are the order of every sum (a pair
// sits in its lower member's row, a particle's shares add up in its partners' id order) and the
// threads take runs of them, so they decide how far apart in memory neighbours lie and where two
// threads' ranges meet. A file's own ids may run in any order (layer by layer, as other codes
// insert grains): its particles are numbered as the placement numbers those it lays out, and the
// file's ids stay their labels, which every output shows.
#pragma once
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

// Numbers the particles 0..N-1 slice by slice across the container's longer horizontal axis,
// layer by layer within a slice, then along the other axis (slices and layers one placement
// pitch thick, 2.1 of the largest radii), and stores them in that order. Depends on the
// positions and radii only (the labels break exact ties), so the same grains listed in any
// order, under any ids, get the same numbers.
void number_by_slices(Particles &p, const ContainerSpec &container);

}  // namespace tribo
