// Physical constants (SI, CODATA 2018).
#pragma once
#include <numbers>

namespace tribo {
inline constexpr double kElementaryCharge = 1.602176634e-19;  // C
inline constexpr double kVacuumPermittivity = 8.8541878128e-12;  // F/m
// Coulomb's constant 1 / (4 pi eps0).
inline constexpr double kCoulomb = 1.0 / (4.0 * std::numbers::pi * kVacuumPermittivity);
}  // namespace tribo
