// The names of materials, species and walls: they become CSV cells and column
// names (series.csv's force_<wall>_N), so they are kept to a safe set of
// characters and must tell the things they name apart.
#pragma once
#include "scenario/scenario.hpp"

namespace tribo {

// Throws an Error at the offending name key: a character outside the set, a
// name given twice, or a wall named like a box face.
void check_names(const Scenario &sc);
// The same for feeders, outlets and bins.
void check_flow_names(const Scenario &sc);

}  // namespace tribo
