// bench/field: time per field evaluation of the direct and mesh solvers at
// growing N (a charged bed at constant density above a grounded floor, the
// box growing in all three directions), the mesh's relative rms error against
// the exact sum at a sample of 400 particles, the mesh step's cost over a
// step without field, and the fitted growth exponent of each.
// Usage: bench_field [N ...]   (default 1000 10000 100000); under mpirun the
// solvers share the work between the ranks (the root prints).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <fmt/format.h>

#include "charging/charging_law.hpp"
#include "field/mesh_solver.hpp"
#include "parallel/comm.hpp"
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

double seconds_per_step(Simulation &sim, int reps) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) sim.step();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
}

// The exact field (free space plus the grounded floor z = 0's images) at a
// sample of particles, against the solver's: relative rms error over the sample.
double sampled_error(const Particles &p, std::size_t samples) {
  const std::size_t n = p.size(), stride = std::max<std::size_t>(1, n / samples);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < n; i += stride) {
    Vec3 e;
    for (std::size_t j = 0; j < n; ++j) {
      if (p.charge[j] == 0) continue;
      const Vec3 image{p.x[j].x, p.x[j].y, -p.x[j].z};
      const Vec3 di = p.x[i] - image;
      e += (kCoulomb * -p.charge[j] / std::pow(norm2(di), 1.5)) * di;
      if (j == i) continue;
      const Vec3 d = p.x[i] - p.x[j];
      e += (kCoulomb * p.charge[j] / std::pow(norm2(d), 1.5)) * d;
    }
    num += norm2(p.efield[i] - e);
    den += norm2(e);
  }
  return std::sqrt(num / den);
}

}  // namespace

int main(int argc, char **argv) {
  MpiSession mpi(argc, argv);
  const bool root = Comm::world().root();
  std::vector<long> sizes;
  for (int a = 1; a < argc; ++a) sizes.push_back(std::atol(argv[a]));
  if (sizes.empty()) sizes = {1000, 10000, 100000};
  if (root) std::printf("%9s %13s %13s %13s %13s %10s %11s\n", "N", "direct s/step", "mesh s/step", "none s/step",
              "mesh / none", "mesh error", "mesh nodes");
  std::vector<double> ln_n, ln_direct, ln_mesh, ln_nd;
  for (long n : sizes) {
    const int reps = n >= 1000000 ? 1 : 3;
    const Scenario none_sc = parse_scenario(bed(n, "none"), "bench");
    double t_none;
    {
      Simulation none(none_sc);
      t_none = seconds_per_step(none, 5);
    }
    const Scenario mesh_sc = parse_scenario(bed(n, "mesh"), "bench");
    MeshParameters par;
    make_mesh_solver(mesh_sc, 1e-3, &par);
    Simulation mesh(mesh_sc);
    // the field of the first evaluation, before anything moved
    const RunState all = mesh.gather();  // every particle, on the root
    const double err = root ? sampled_error(all.particles, 400) : 0.0;
    const double t_mesh = seconds_per_step(mesh, reps);
    double t_direct = NAN;
    if (n <= 20000) {
      const Scenario direct_sc = parse_scenario(bed(n, "direct"), "bench");
      Simulation direct(direct_sc);
      t_direct = seconds_per_step(direct, 1);
      ln_direct.push_back(std::log(t_direct - t_none));
      ln_nd.push_back(std::log(static_cast<double>(n)));
    }
    ln_n.push_back(std::log(static_cast<double>(n)));
    ln_mesh.push_back(std::log(std::max(t_mesh - t_none, 1e-9)));
    if (root) std::printf("%9ld %13.4g %13.4g %13.4g %13.4g %10.3g %11.3g\n", n, t_direct, t_mesh, t_none, t_mesh / t_none, err,
                static_cast<double>(par.nodes[0]) * par.nodes[1] * par.nodes[2]);
    std::fflush(stdout);
  }
  auto slope = [](const std::vector<double> &x, const std::vector<double> &y) {
    const std::size_t m = y.size();
    if (m < 2) return std::nan("");
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < m; ++k) {
      sx += x[k]; sy += y[k]; sxx += x[k] * x[k]; sxy += x[k] * y[k];
    }
    const double dm = static_cast<double>(m);
    return (dm * sxy - sx * sy) / (dm * sxx - sx * sx);
  };
  if (root) std::printf("growth exponent (field part of a step): direct %.2f, mesh %.2f\n", slope(ln_nd, ln_direct),
              slope(ln_n, ln_mesh));
  return 0;
}
