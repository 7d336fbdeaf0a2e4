// Shared set-up for tests: a scenario from TOML text with one material.
#pragma once
#include <string>

#include <fmt/format.h>

#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

namespace tribo::test {

// A number as TOML text, with every digit (std::to_string would print 2.5e-8 as 0.000000).
inline std::string num(double x) { return fmt::format("{:.17g}", x); }

// A scenario with material "M" (E, nu, rho given), a big box far from the
// particles, no gravity unless asked, and one species "S" of radius r.
inline std::string base_scenario(double E = 2.4e9, double nu = 0.35, double rho = 1200, double r = 1.5e-3,
                                 const std::string &extra = "") {
  return "[simulation]\ngravity = 0.0\n"
         "[[material]]\nname = \"M\"\ndensity = " + num(rho) +
         "\nyoungs_modulus = " + num(E) + "\npoisson_ratio = " + num(nu) +
         "\n[container]\nsize = [1.0, 1.0, 1.0]\norigin = [-0.5, -0.5, -0.5]\nmaterial = \"M\"\n"
         "[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 0\nradius = " + num(r) + "\n" + extra;
}

inline Particles two_spheres(const Scenario &sc, double r, double gap, double speed) {
  Particles p;
  const double rho = sc.materials[0].density;
  p.add(0, 0, 0, {-(r + 0.5 * gap), 0, 0}, {0.5 * speed, 0, 0}, r, rho, 0);
  p.add(1, 0, 0, {r + 0.5 * gap, 0, 0}, {-0.5 * speed, 0, 0}, r, rho, 0);
  return p;
}

}  // namespace tribo::test
