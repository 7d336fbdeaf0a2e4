// Physical constants (SI, CODATA 2018).
#pragma once

namespace tribo {
inline constexpr double kElementaryCharge = 1.602176634e-19;  // C
inline constexpr double kVacuumPermittivity = 8.8541878128e-12;  // F/m
}  // namespace tribo
