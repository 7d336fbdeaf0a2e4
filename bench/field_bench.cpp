// bench/field: time per field evaluation of the direct and mesh solvers at
// growing N (a charged bed at constant density above a grounded floor, box
// growing in x and y), the mesh's relative rms error against direct where
// direct is affordable, and the fitted growth exponent of each.
// Usage: bench_field [N ...]   (default 1000 10000 100000)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <fmt/format.h>

#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

namespace {

std::string bed(long n, const char *solver) {
  // a box growing in all three directions with N, grounded floor, insulating sides, open top (where the
  // direct sum with the floor's image is exact); the particles fill it from the floor
  const double side = 0.03 * std::cbrt(n / 1000.0);
  return fmt::format(R"([simulation]
gravity = 0.0
dt = 2e-7
seed = 11
[[material]]
name = "M"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.35
[container]
size = [{0}, {0}, {0}]
material = "M"
side_electrical = "insulating"
[[species]]
name = "S"
material = "M"
count = {1}
radius = 1e-3
initial_charge = "-5 pC"
initial_charge_std = "10 pC"
[field]
solver = "{2}"
)", side, n, solver);
}

double seconds_per_eval(Simulation &sim, int reps) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) sim.step();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
}

}  // namespace

int main(int argc, char **argv) {
  std::vector<long> sizes;
  for (int a = 1; a < argc; ++a) sizes.push_back(std::atol(argv[a]));
  if (sizes.empty()) sizes = {1000, 10000, 100000};
  std::printf("%10s %14s %14s %14s %14s %12s\n", "N", "direct s/step", "mesh s/step", "none s/step", "mesh - none",
              "mesh error");
  std::vector<double> ln_n, ln_direct, ln_mesh;
  for (long n : sizes) {
    const Scenario none_sc = parse_scenario(bed(n, "none"), "bench");
    Simulation none(none_sc);
    const double t_none = seconds_per_eval(none, 5);
    const Scenario mesh_sc = parse_scenario(bed(n, "mesh"), "bench");
    Simulation mesh(mesh_sc);
    const double t_mesh = seconds_per_eval(mesh, 3);
    double t_direct = NAN, err = NAN;
    if (n <= 20000) {
      const Scenario direct_sc = parse_scenario(bed(n, "direct"), "bench");
      Simulation direct(direct_sc);
      // the same particles, unmoved: compare the fields of the first evaluation
      Simulation mesh0(mesh_sc);
      double num = 0, den = 0;
      for (std::size_t i = 0; i < direct.particles().size(); ++i) {
        num += norm2(mesh0.particles().efield[i] - direct.particles().efield[i]);
        den += norm2(direct.particles().efield[i]);
      }
      err = std::sqrt(num / den);
      t_direct = seconds_per_eval(direct, 1);
      ln_direct.push_back(std::log(t_direct - t_none));
    }
    ln_n.push_back(std::log(static_cast<double>(n)));
    ln_mesh.push_back(std::log(std::max(t_mesh - t_none, 1e-9)));
    std::printf("%10ld %14.4g %14.4g %14.4g %14.4g %12.3g\n", n, t_direct, t_mesh, t_none, t_mesh - t_none, err);
  }
  auto slope = [&](const std::vector<double> &y) {
    const std::size_t m = y.size();
    if (m < 2) return std::nan("");
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < m; ++k) {
      sx += ln_n[k]; sy += y[k]; sxx += ln_n[k] * ln_n[k]; sxy += ln_n[k] * y[k];
    }
    const double dm = static_cast<double>(m);
    return (dm * sxy - sx * sy) / (dm * sxx - sx * sx);
  };
  std::printf("growth exponent (field part of a step): direct %.2f, mesh %.2f\n", slope(ln_direct), slope(ln_mesh));
  return 0;
}
