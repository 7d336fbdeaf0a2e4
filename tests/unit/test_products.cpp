// Purity and recovery (src/flow/products.hpp) on a small case worked out by hand, and the
// splitter curve from the leaving points.
#include <gtest/gtest.h>

#include <cmath>

#include "flow/outlets.hpp"
#include "flow/products.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

Scenario two_bins() {
  return parse_scenario(tribo::test::base_scenario() +
                            "[[species]]\nname = \"T\"\nmaterial = \"M\"\ncount = 0\nradius = 1e-3\n"
                            "[[outlet]]\nname = \"floor\"\nbelow = -0.4\n"
                            "[[bin]]\nname = \"L\"\nfrom = -0.5\nto = 0.0\n[[bin]]\nname = \"R\"\nfrom = 0.0\nto = 0.5\n",
                        "bins");
}

Departure left(int species, double mass, double x, int bin, int outlet = 0) {
  Departure d;
  d.species = species;
  d.mass = mass;
  d.x = {x, 0, -0.4};
  d.outlet = outlet;
  d.bin = bin;
  return d;
}

}  // namespace

TEST(Products, PurityAndRecoveryOfASmallCaseByHand) {
  // fed: S 3 g, T 2 g. Bin L: S 1 g, T 0.5 g. Bin R: S 1.5 g. Lost: T 0.5 g. Still in flight:
  // S 0.5 g, T 1 g (they lower the recoveries).
  const Scenario sc = two_bins();
  std::vector<Tally> fed(2);
  fed[0].mass = 3e-3;
  fed[1].mass = 2e-3;
  const std::vector<Departure> d = {left(0, 0.6e-3, -0.2, 0), left(0, 0.4e-3, -0.1, 0), left(1, 0.5e-3, -0.3, 0),
                                    left(0, 1.5e-3, 0.2, 1),  left(1, 0.5e-3, 9.0, Departure::kNoBin, Departure::kLost)};
  const std::vector<Product> p = collect_products(sc, d);
  ASSERT_EQ(p.size(), 4u);  // L, R, the floor's rest, the lost
  EXPECT_EQ(p[0].bin, "L");
  EXPECT_EQ(p[3].outlet, "lost");
  EXPECT_EQ(p[0].species[0].count, 2);
  EXPECT_NEAR(p[0].purity(0), 1.0 / 1.5, 1e-15);   // S in L: 1 g of 1.5 g
  EXPECT_NEAR(p[0].purity(1), 0.5 / 1.5, 1e-15);
  EXPECT_NEAR(p[0].recovery(0, fed), 1.0 / 3.0, 1e-15);  // of the 3 g fed
  EXPECT_NEAR(p[0].recovery(1, fed), 0.5 / 2.0, 1e-15);
  EXPECT_NEAR(p[1].purity(0), 1.0, 1e-15);
  EXPECT_NEAR(p[1].recovery(0, fed), 0.5, 1e-15);
  EXPECT_EQ(p[1].recovery(1, fed), 0.0);
  EXPECT_TRUE(std::isnan(p[2].purity(0)));  // nothing outside the bins
  EXPECT_NEAR(p[3].recovery(1, fed), 0.25, 1e-15);
  // the splitter at 0 gives the bins' products; at -0.15 S's 0.6 g at -0.2 and T's 0.5 g fall below
  const std::vector<SplitPoint> curve = splitter_curve(sc, d, 0, 21);
  ASSERT_EQ(curve.size(), 21u);
  EXPECT_DOUBLE_EQ(curve.front().at, -0.5);
  EXPECT_DOUBLE_EQ(curve.back().at, 0.5);
  const SplitPoint &mid = curve[10];
  EXPECT_DOUBLE_EQ(mid.at, 0.0);
  EXPECT_NEAR(side_purity(mid.below, 0), 1.0 / 1.5, 1e-15);
  EXPECT_NEAR(side_recovery(mid.above, 0, fed), 0.5, 1e-15);
  const SplitPoint &at = curve[7];  // -0.15
  EXPECT_NEAR(at.at, -0.15, 1e-15);
  EXPECT_NEAR(at.below[0], 0.6e-3, 1e-18);
  EXPECT_NEAR(at.below[1], 0.5e-3, 1e-18);
  EXPECT_NEAR(side_purity(at.above, 0), 1.0, 1e-12);  // only S above -0.15
  EXPECT_NEAR(side_recovery(at.above, 0, fed), 1.9 / 3.0, 1e-12);
}

TEST(Products, AGrainLeavesWhereItsCentreCrossedThePlane) {
  const Scenario sc = two_bins();
  const Outlets outlets(sc);
  Particles p;
  p.add(7, 0, 0, {0.01, 0.0, -0.41}, {-2.0, 0.0, -4.0}, 1e-3, 1000, 1e-12);
  EXPECT_EQ(outlets.hit(p.x[0]), 0);
  EXPECT_EQ(outlets.hit({0, 0, -0.39}), -1);
  const Departure d = outlets.departure(p, 0, 0, 1.0);
  // 0.01 m below the plane at 4 m/s down: it crossed 2.5 ms ago, 5 mm to the right of here
  EXPECT_NEAR(d.time, 1.0 - 0.0025, 1e-15);
  EXPECT_NEAR(d.x.x, 0.015, 1e-15);
  EXPECT_DOUBLE_EQ(d.x.z, -0.4);
  EXPECT_EQ(d.bin, 1);  // x > 0: R
  EXPECT_EQ(d.id, 7);
}
