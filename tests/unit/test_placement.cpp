#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "particles/placement.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

// The placement fills its lattice layer by layer but numbers the grains slice by slice across
// the longer horizontal axis, layer by layer within a slice (so that the threads' runs of ids
// meet over a small vertical plane): along the ids the slice never goes back, nor the layer
// within a slice.
TEST(Placement, NumbersGrainsSliceBySliceAcrossTheLongerAxis) {
  for (const std::string size : {R"(["64 mm", "26 mm", "40 mm"])", R"(["26 mm", "64 mm", "40 mm"])"}) {
    const std::string text = R"([simulation]
duration = 0.0
dt = "1 us"

[[material]]
name = "grain"
density = "1200 kg/m^3"
youngs_modulus = "2.4 GPa"
poisson_ratio = 0.35

[container]
size = )" + size + R"(
periodic = ["x", "y"]
open_top = true
material = "grain"

[[species]]
name = "grain"
material = "grain"
count = 700
radius = "1.5 mm"
)";
    const Scenario sc = parse_scenario(text, "s.toml");
    Rng rng(3);
    const Particles p = place_particles(sc, rng);
    ASSERT_EQ(p.size(), 700u);
    const int slow = sc.container.size[0] >= sc.container.size[1] ? 0 : 1;
    const double pitch = 2 * 1.5e-3 * 1.05;  // the lattice's layers
    const double step = sc.container.size[slow] / std::floor(sc.container.size[slow] / pitch);
    std::vector<std::size_t> by_id(p.size());
    std::iota(by_id.begin(), by_id.end(), 0);
    std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
    std::pair<long, long> last{-1, -1};
    int slices = 0;
    for (std::size_t i : by_id) {
      const long slice = std::lround((p.x[i][slow] - sc.container.origin[slow]) / step - 0.5);
      const long layer = std::lround((p.x[i].z - sc.container.origin.z) / pitch - 0.5);
      const std::pair<long, long> now{slice, layer};
      EXPECT_LE(last, now) << "particle id " << p.id[i] << " in " << size;
      slices += slice != last.first;
      last = now;
    }
    EXPECT_EQ(slices, 20) << size;  // every slice of the longer axis holds grains
  }
}
