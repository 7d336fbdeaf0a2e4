// bench/mesh_accuracy: the mesh field's relative rms error against the direct
// sum on a charged bed (5000 spheres between a grounded floor and lid, the
// sides insulating) for a range of grid spacings (times the default) and orders; the
// table the defaults of field.grid_spacing and field.order were chosen from.
// Usage: bench_mesh_accuracy [accuracy] [count] [order] [spacing]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

namespace {

std::string box(const std::string &field, long count) {
  return fmt::format(R"([simulation]
gravity = 0.0
dt = 2e-7
seed = 3
[[material]]
name = "M"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.35
[container]
size = [0.04, 0.04, 0.02]
material = "M"
electrical = "grounded"
side_electrical = "insulating"
open_top = false
[[species]]
name = "S"
material = "M"
count = {}
radius = 0.5e-3
initial_charge = "0.2 pC"
initial_charge_std = "1 pC"
[field]
{}
)", count, field);
}

}  // namespace

int main(int argc, char **argv) {
  std::vector<int> kOrders = {4, 5, 6, 7};
  std::vector<double> kSpacings = {0.5, 0.75, 1.0, 1.25, 1.5};
  if (argc > 3) kOrders = {std::atoi(argv[3])};
  if (argc > 4) kSpacings = {std::atof(argv[4])};
  const std::string extra = argc > 5 ? fmt::format("\npadding = {}", argv[5]) : std::string();
  const double accuracy = argc > 1 ? std::atof(argv[1]) : 1e-4;
  const long count = argc > 2 ? std::atol(argv[2]) : 5000;
  Simulation direct(parse_scenario(box("solver = \"direct\"\nimage_order = 60", count), "direct"));
  std::printf("accuracy %g, %ld particles\n%8s %8s %12s %10s\n", accuracy, count, "order", "spacing", "rms error",
              "s/step");
  for (int order : kOrders)
    for (double spacing : kSpacings) {
      Simulation mesh(parse_scenario(
          box(fmt::format("solver = \"mesh\"\naccuracy = {}\norder = {}\ngrid_spacing = {}{}", accuracy, order, spacing, extra),
              count),
          "mesh"));
      Simulation timed(parse_scenario(
          box(fmt::format("solver = \"mesh\"\naccuracy = {}\norder = {}\ngrid_spacing = {}{}", accuracy, order, spacing, extra),
              count),
          "mesh"));
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < 3; ++r) timed.step();
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 3;
      double num = 0, den = 0;
      for (std::size_t i = 0; i < direct.particles().size(); ++i) {
        num += norm2(mesh.particles().efield[i] - direct.particles().efield[i]);
        den += norm2(direct.particles().efield[i]);
      }
      std::printf("%8d %8.2f %12.3g %10.3g\n", order, spacing, std::sqrt(num / den), t);
    }
  return 0;
}
