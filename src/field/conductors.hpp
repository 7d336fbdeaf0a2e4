// Which walls the granules' field sees as conductors (their images): the
// container's grounded faces and electrodes, and for the direct sum also free
// grounded [[wall]] planes. Combinations the solvers cannot represent are
// refused here, with what is supported.
#pragma once
#include <vector>

#include "scenario/scenario.hpp"
#include "walls/wall.hpp"

namespace tribo {

// Sets Wall::imaged for the scenario's field solver; throws Error (at the
// offending wall's key) for a grounded free wall the solver cannot image.
void choose_imaged_walls(const Scenario &sc, std::vector<Wall> &walls);

}  // namespace tribo
