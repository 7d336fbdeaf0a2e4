// What each law of the table (laws/registry.hpp) declares besides its
// force: the scenario keys it needs, and the impact its contact time is
// estimated for (run/timestep.cpp checks the step against that time).
#pragma once
#include <string_view>

namespace tribo {

// A scenario key the law needs; the loader names it when it is missing.
struct LawParameter {
  std::string_view key;   // schema path, "contact.stiffness"
  std::string_view unit;  // for the message, "N/m"
};

// One expected impact: a particle on another (or on a wall: m* = m, R* = R).
struct ImpactEstimate {
  double m_star = 0;     // kg
  double r_star = 0;     // m
  double e_star = 0;     // Pa, mechanical
  double stiffness = 0;  // N/m, contact.stiffness where given, else 0
  double speed = 0;      // m/s, the largest expected
};

}  // namespace tribo
