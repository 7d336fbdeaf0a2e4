// The scenario's feeders, outlets and bins, read from its resolved table and checked
// against the container: an inlet inside it, one kind of outlet each, bins that do not overlap.
#pragma once
#include "scenario/scenario.hpp"

namespace tribo {

// Reads sc.resolved's [[feeder]], [[outlet]] and [[bin]] into sc (after the container and species).
void read_flow(Scenario &sc);

}  // namespace tribo
