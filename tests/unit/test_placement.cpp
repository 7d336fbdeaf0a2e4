#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "core/rng.hpp"
#include "io/particles_csv.hpp"
#include "particles/numbering.hpp"
#include "particles/placement.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

namespace {

// 700 grains of 1.5 mm in a box periodic in x and y, `size` its three sides
Scenario slab(const std::string &size) {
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
  return parse_scenario(text, "s.toml");
}

}  // namespace

// The placement fills its lattice layer by layer but numbers the grains slice by slice across
// the longer horizontal axis, layer by layer within a slice (so that the threads' runs of ids
// meet over a small vertical plane): along the ids the slice never goes back, nor the layer
// within a slice.
TEST(Placement, NumbersGrainsSliceBySliceAcrossTheLongerAxis) {
  for (const std::string size : {R"(["64 mm", "26 mm", "40 mm"])", R"(["26 mm", "64 mm", "40 mm"])"}) {
    const Scenario sc = slab(size);
    Rng rng(3);
    const Particles p = place_particles(sc, rng);
    ASSERT_EQ(p.size(), 700u);
    const int slow = sc.container.size[0] >= sc.container.size[1] ? 0 : 1;
    const double pitch = 2 * 1.5e-3 * 1.05;  // the lattice's layers, and the slices' width
    std::vector<std::size_t> by_id(p.size());
    std::iota(by_id.begin(), by_id.end(), 0);
    std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
    std::pair<long, long> last{-1, -1};
    int slices = 0;
    for (std::size_t i : by_id) {
      const auto slice = static_cast<long>(std::floor((p.x[i][slow] - sc.container.origin[slow]) / pitch));
      const auto layer = static_cast<long>(std::floor((p.x[i].z - sc.container.origin.z) / pitch));
      const std::pair<long, long> now{slice, layer};
      EXPECT_LE(last, now) << "particle id " << p.id[i] << " in " << size;
      slices += slice != last.first;
      last = now;
    }
    EXPECT_GE(slices, 19) << size;  // each of the lattice's 19 columns along the longer axis holds grains
  }
}

// A bed read from a file is numbered as the placement numbers the grains it lays out, whatever
// the file's order and ids: a placed bed, listed backwards and in a shuffled order under other
// ids, gets the placement's numbers back, each grain its own, and keeps the file's ids as labels.
TEST(Placement, ABedReadFromAFileIsNumberedAsAPlacedOne) {
  for (const std::string size : {R"(["64 mm", "26 mm", "40 mm"])", R"(["26 mm", "64 mm", "40 mm"])"}) {
    const Scenario sc = slab(size);
    Rng rng(5);
    Particles placed = place_particles(sc, rng);
    {  // stored in id order, as a run stores them
      std::vector<std::size_t> by_id(placed.size());
      std::iota(by_id.begin(), by_id.end(), 0);
      std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return placed.id[a] < placed.id[b]; });
      placed.for_each_field([&](auto &a) {
        auto copy = a;
        for (std::size_t k = 0; k < by_id.size(); ++k) a[k] = copy[by_id[k]];
      });
    }
    for (std::size_t i = 0; i < placed.size(); ++i) placed.label[i] = 1000 + 7 * placed.id[i];
    for (const bool shuffle : {false, true}) {
      std::vector<std::size_t> order(placed.size());
      std::iota(order.begin(), order.end(), 0);
      std::reverse(order.begin(), order.end());
      if (shuffle)
        for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
      Particles file = placed;
      file.for_each_field([&](auto &a) {
        auto copy = a;
        for (std::size_t k = 0; k < order.size(); ++k) a[k] = copy[order[k]];
      });
      for (std::size_t k = 0; k < file.size(); ++k) file.id[k] = file.label[k];  // as the reader sets them
      number_by_slices(file, sc.container);
      ASSERT_EQ(file.size(), placed.size());
      for (std::size_t k = 0; k < file.size(); ++k) {
        EXPECT_EQ(file.id[k], static_cast<std::int64_t>(k));  // stored in their order
        const auto at = static_cast<std::size_t>((file.label[k] - 1000) / 7);  // the placed grain
        ASSERT_LT(at, placed.size());
        ASSERT_EQ(placed.id[at], static_cast<std::int64_t>(at));
        EXPECT_EQ(placed.id[at], file.id[k]) << "label " << file.label[k] << " in " << size;
        EXPECT_EQ(placed.x[at].x, file.x[k].x);
        EXPECT_EQ(placed.x[at].z, file.x[k].z);
      }
    }
  }
}

// A window holding a sliver of a wide distribution: every draw inside it and spread over it
// (rejection gave up after 100000 tries a grain and used the mean); a fair window draws as before.
TEST(Placement, NarrowTruncationWindowsAreDrawnExactly) {
  using K = RadiusDistribution::Kind;
  for (const K kind : {K::Normal, K::LogNormal}) {
    const RadiusDistribution d{kind, 1.5e-3, 1e-3, 1.5e-3, 1.5e-3 + 1e-7};  // about 4e-5 of it
    ASSERT_LT(d.window_mass(), 1e-4);
    ASSERT_GT(d.window_mass(), 1e-6);
    Rng rng(7);
    double sum = 0, lo = 1, hi = 0;
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
      const double r = draw_radius(d, rng);
      ASSERT_GE(r, d.min);
      ASSERT_LE(r, d.max);
      sum += r;
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    // nearly flat over so narrow a window: the mean near its middle, the draws reaching both edges
    EXPECT_NEAR(sum / n, 0.5 * (d.min + d.max), 0.02 * (d.max - d.min));
    EXPECT_LT(lo - d.min, 0.01 * (d.max - d.min));
    EXPECT_LT(d.max - hi, 0.01 * (d.max - d.min));
    // the inverse distribution function maps [0, 1) onto the window, in order
    EXPECT_NEAR(d.draw_in_window(0.0), d.min, 1e-6 * (d.max - d.min));
    EXPECT_NEAR(d.draw_in_window(0.5), 0.5 * (d.min + d.max), 1e-3 * (d.max - d.min));
  }
  // a window of the usual kind keeps rejection: the same radii as the rejection loop gives
  const RadiusDistribution fair{K::Normal, 1.5e-3, 1e-4, 1.2e-3, 1.8e-3};
  Rng a(3), b(3);
  for (int k = 0; k < 1000; ++k) {
    double r;
    do r = fair.mean + fair.std * b.normal(); while (r < fair.min || r > fair.max);
    ASSERT_EQ(draw_radius(fair, a), r);
  }
  // an exact quantile: the first quartile of a window one standard deviation each side
  // (Python's statistics.NormalDist: inv_cdf(cdf(-1) + 0.25 (cdf(1) - cdf(-1))))
  const RadiusDistribution wide{K::Normal, 0.0, 1.0, -1.0, 1.0};
  EXPECT_NEAR(wide.draw_in_window(0.25), -0.4417705466865812, 1e-12);
}

// Grains read from a file that overlap across a periodic side are refused at the later row,
// with both ids; grains just touching across it are a bed like any other.
TEST(Placement, ABedFileWithOverlapsAcrossAPeriodicSideIsRefused) {
  const Scenario sc = slab(R"(["30 mm", "30 mm", "40 mm"])");
  const auto file = std::filesystem::temp_directory_path() / ("tribodem_overlap_" + std::to_string(::getpid()) + ".csv");
  auto read = [&](double x2) {
    std::ofstream(file) << "id,x,y,z,vx,vy,vz,radius,species\n"
                        << "7,0.0015,0.01,0.0015,0,0,0,0.0015,grain\n"
                        << "9," << x2 << ",0.01,0.0015,0,0,0,0.0015,grain\n";
    std::string e;
    try {
      read_particles_csv(sc, file);
    } catch (const Error &err) {
      e = err.what();
    }
    return e;
  };
  EXPECT_EQ(read(0.0285), "");  // 3 mm apart through the side at x = 0: touching
  const std::string e = read(0.0290);
  std::filesystem::remove(file);
  EXPECT_NE(e.find(file.string() + ":3: particles 9 (this row) and 7 (row 2) overlap by 33.3 %"), std::string::npos) << e;
}
