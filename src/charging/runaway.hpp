// A charge no grain holds: the sign that the exchange ran away.
#pragma once
#include <cmath>

#include "core/constants.hpp"

namespace tribo {

// A surface field |q| / (4 pi eps0 R^2) past this is a charge no grain holds
// (300 times air breakdown): a run stops there as a runaway exchange.
inline constexpr double kRunawayField = 1e9;  // V/m

// A grain of radius r holding q past that (NaN too).
inline bool runaway_charge(double q, double r) { return !(std::fabs(q) * kCoulomb <= kRunawayField * r * r); }

}  // namespace tribo
