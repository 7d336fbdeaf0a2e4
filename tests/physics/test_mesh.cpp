// docs/model.md section 9, check 9 and check 8 for the mesh solver: the mesh field
// against the direct sum (with the same conducting faces) on a charged bed,
// and the image force of a grounded floor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include <omp.h>

#include "charging/charging_law.hpp"
#include "field/erfc_kernel.hpp"
#include "field/mesh_solver.hpp"
#include "field/short_range.hpp"
#include "core/rng.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

const double kEps0 = 8.8541878128e-12;

std::string charged_box(const std::string &solver, const std::string &extra, int count, bool closed) {
  return "[simulation]\ngravity = 0.0\ndt = 2e-7\nseed = 3\n"
         "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
         "[container]\nsize = [0.04, 0.04, 0.02]\nmaterial = \"M\"\nelectrical = \"grounded\"\n"
         "side_electrical = \"insulating\"\nopen_top = " + std::string(closed ? "false" : "true") +
         "\n[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = " + std::to_string(count) +
         "\nradius = 0.5e-3\ninitial_charge = \"0.2 pC\"\ninitial_charge_std = \"1 pC\"\n"
         "[field]\nsolver = \"" + solver + "\"\n" + extra;
}

// A box periodic in x and y, its grains placed by the test, the mesh field on.
std::string periodic_mesh_box(const std::string &size, const std::string &container, const std::string &field = "") {
  return "[simulation]\ngravity = 0.0\ndt = 2e-7\n"
         "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
         "[container]\nsize = " + size + "\nperiodic = [\"x\", \"y\"]\nmaterial = \"M\"\n" + container +
         "[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 0\nradius = 0.5e-3\n"
         "[field]\nsolver = \"mesh\"\n" + field;
}

// A square lattice of 10 x 10 equal charges q, a apart, at height z0 (particles 0 to 99), and
// uncharged probes below and above it (100 at 3 mm, 101 at 25 mm).
Particles charge_sheet_with_probes(double q, double a, double z0) {
  Particles p;
  int id = 0;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) p.add(id++, 0, 0, {(i + 0.5) * a, (j + 0.5) * a, z0}, {}, 0.5e-3, 1200, q);
  p.add(id++, 0, 0, {0.5 * a, 1.0 * a, 3e-3}, {}, 0.5e-3, 1200, 0.0);
  p.add(id++, 0, 0, {0.5 * a, 1.0 * a, 25e-3}, {}, 0.5e-3, 1200, 0.0);
  return p;
}

double relative_rms(const std::vector<Vec3> &a, const std::vector<Vec3> &ref) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += norm2(a[i] - ref[i]);
    den += norm2(ref[i]);
  }
  return std::sqrt(num / den);
}

}  // namespace

TEST(Mesh, AgreesWithTheDirectSumOnABedBetweenGroundedPlates) {
  // floor and lid grounded, sides insulating: the direct sum takes the images in floor and lid
  const Scenario direct = parse_scenario(charged_box("direct", "image_order = 60\n", 5000, true), "t");
  const Scenario mesh = parse_scenario(charged_box("mesh", "", 5000, true), "t");
  Simulation sd(direct), sm(mesh);
  ASSERT_EQ(sd.particles().size(), 5000u);
  const double err = relative_rms(sm.particles().efield, sd.particles().efield);
  RecordProperty("relative_rms_error", std::to_string(err));
  std::printf("mesh vs direct, 5000 charged particles between grounded plates: relative rms field error %.3g\n", err);
  EXPECT_LT(err, 1e-3);
}

TEST(Mesh, AgreesWithTheDirectSumAboveAGroundedFloor) {
  // insulating sides and an open top: the mesh solves in free space; the direct sum takes the floor's image
  const Scenario direct = parse_scenario(charged_box("direct", "", 5000, false), "t");
  const Scenario mesh = parse_scenario(charged_box("mesh", "", 5000, false), "t");
  Simulation sd(direct), sm(mesh);
  const double err = relative_rms(sm.particles().efield, sd.particles().efield);
  std::printf("mesh vs direct, 5000 charged particles above a grounded floor: relative rms field error %.3g\n", err);
  EXPECT_LT(err, 1e-3);
}

TEST(Mesh, FreeSpaceAroundANetChargedBed) {
  // Insulating sides and an open top: the mesh solves in free space (no padded faces). A bed with
  // a large net charge (-5 pC a grain, spread 2 pC) feels any grounded padding: negative control
  // with an explicit field.padding, which grounds faces 40 mm out, as the mesh did before
  auto text = [](const std::string &solver, const std::string &extra) {
    return "[simulation]\ngravity = 0.0\ndt = 2e-7\nseed = 4\n"
           "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
           "[container]\nsize = [0.03, 0.03, 0.02]\nmaterial = \"M\"\nelectrical = \"grounded\"\n"
           "side_electrical = \"insulating\"\nopen_top = true\n"
           "[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 4000\nradius = 0.5e-3\n"
           "initial_charge = \"-5 pC\"\ninitial_charge_std = \"2 pC\"\n"
           "[field]\nsolver = \"" + solver + "\"\n" + extra;
  };
  Simulation sd(parse_scenario(text("direct", ""), "direct"));
  Simulation sm(parse_scenario(text("mesh", ""), "mesh"));
  Simulation sp(parse_scenario(text("mesh", "padding = 0.04\n"), "padded"));
  const double err = relative_rms(sm.particles().efield, sd.particles().efield);
  const double err_padded = relative_rms(sp.particles().efield, sd.particles().efield);
  std::printf("mesh vs direct, 4000 grains of -5 pC, insulating sides, open top: free space %.3g, padded %.3g\n", err,
              err_padded);
  EXPECT_LT(err, 1e-3);
  EXPECT_GT(err_padded, 2 * err);
}

TEST(Mesh, ImageForceOfAGroundedFloor) {
  const double q = 1e-11, R = 0.5e-3;
  for (double z : {1.05 * R, 2 * R, 5 * R, 10 * R}) {
    const Scenario sc = parse_scenario(charged_box("mesh", "", 0, false), "t");
    Particles p;
    p.add(0, 0, 0, {0.02, 0.02, z}, {}, R, 1200, q);
    Simulation sim(sc, std::move(p));
    const double expected = -q * q / (16 * M_PI * kEps0 * z * z);
    std::printf("image force (mesh) at z = %.2f R: F / theory = %.6f\n", z / R, sim.particles().f[0].z / expected);
    EXPECT_NEAR(sim.particles().f[0].z / expected, 1.0, 0.01) << "z = " << z;
  }
}

TEST(Mesh, PeriodicSheetOfChargeAboveAGroundedFloor) {
  // a square lattice of equal charges at height z0, periodic in x and y, grounded floor, open top:
  // at the sheet the image sheet pulls with sigma / (2 eps0); below it the field is sigma / eps0
  // towards the floor, above it zero (Gauss's law with the image sheet)
  const double q = 1e-12, a = 4e-3, z0 = 10e-3;
  const Scenario sc = parse_scenario(periodic_mesh_box("[0.04, 0.04, 0.03]", ""), "t");
  Simulation sim(sc, charge_sheet_with_probes(q, a, z0));
  const double sigma = q / (a * a);
  const auto &e = sim.particles().efield;
  std::printf("periodic sheet: E at the sheet / (-sigma/2eps0) = %.5f, below / (-sigma/eps0) = %.5f, above = %.3g V/m\n",
              e[0].z / (-sigma / (2 * kEps0)), e[100].z / (-sigma / kEps0), e[101].z);
  EXPECT_NEAR(e[0].z / (-sigma / (2 * kEps0)), 1.0, 1e-3);
  EXPECT_NEAR(e[100].z / (-sigma / kEps0), 1.0, 1e-3);
  EXPECT_LT(std::fabs(e[101].z), 1e-3 * sigma / kEps0);
}

// The same sheet over an insulating floor, nothing conducting: the mesh grounds faces padded
// above and below, and would split the sheet's field between them by where it sits (-1.09 and
// +0.91 of sigma / (2 eps0) here); open faces split it in halves, whatever the padding.
TEST(Mesh, PeriodicSheetOfChargeOverAnInsulatingFloor) {
  const double q = 1e-12, a = 4e-3, z0 = 10e-3;
  for (const char *padding : {"", "padding = 0.1\n"}) {
    const Scenario sc = parse_scenario(periodic_mesh_box("[0.04, 0.04, 0.03]", "electrical = \"insulating\"\n", padding), "t");
    Simulation sim(sc, charge_sheet_with_probes(q, a, z0));
    const double half = q / (a * a) / (2 * kEps0);
    const auto &e = sim.particles().efield;
    std::printf("sheet over an insulating floor%s: E / (sigma/2eps0) at the sheet %.2e, below %.5f, above %.5f\n",
                padding[0] ? " (padding 0.1 m)" : "", e[0].z / half, e[100].z / half, e[101].z / half);
    EXPECT_LT(std::fabs(e[0].z), 1e-3 * half) << padding;
    EXPECT_NEAR(e[100].z / half, -1.0, 1e-3) << padding;
    EXPECT_NEAR(e[101].z / half, 1.0, 1e-3) << padding;
    // the grid a snapshot writes: its potential falls by the same field each way, away from the
    // sheet (there the smooth part is all of it), from the plane-averaged nodes
    GridView g;
    ASSERT_TRUE(sim.field_grid(g));
    ASSERT_FALSE(g.reversed[2]);
    auto plane_mean = [&](double z) {
      const int c = static_cast<int>(std::lround((z - g.origin.z) / g.spacing[2]));
      const std::size_t nxy = static_cast<std::size_t>(g.n[0]) * g.n[1];
      double sum = 0;
      for (std::size_t m = 0; m < nxy; ++m) sum += g.potential[static_cast<std::size_t>(c) * nxy + m];
      return sum / static_cast<double>(nxy);
    };
    const double h = g.spacing[2];
    const double below = -(plane_mean(1e-3 + h) - plane_mean(1e-3)) / h, above = -(plane_mean(27e-3 + h) - plane_mean(27e-3)) / h;
    std::printf("  the grid's potential: -dphi/dz / (sigma/2eps0) below %.5f, above %.5f\n", below / half, above / half);
    EXPECT_NEAR(below / half, -1.0, 1e-3) << padding;
    EXPECT_NEAR(above / half, 1.0, 1e-3) << padding;
  }
}

// Periodic in x and y over a grounded floor, the mesh's top is moved out by a padding over which
// the field's slowest mode, exp(-2 pi z / L), falls to the accuracy at its image (twice the padding
// away). A charge at the box's open top and a probe a quarter period along x beside it (where
// that mode's part of E_x is largest) see the field they see with ten times the padding, to the
// accuracy; with half the padding they do not.
TEST(Mesh, PaddingAboveAPeriodicBedHoldsTheAccuracy) {
  auto field_x = [](const std::string &padding) {
    const Scenario sc = parse_scenario(periodic_mesh_box("[0.04, 0.02, 0.03]", "electrical = \"grounded\"\n", padding), "t");
    Particles p;
    p.add(0, 0, 0, {0.01, 0.01, 0.029}, {}, 0.5e-3, 1200, 1e-12);
    p.add(1, 0, 0, {0.02, 0.01, 0.029}, {}, 0.5e-3, 1200, 0.0);
    Simulation sim(sc, std::move(p));
    return sim.particles().efield[1].x;
  };
  const double pad = 0.04 / (4 * M_PI) * std::log(1e4);  // what the default takes
  const double far = field_x(fmt::format("padding = {}\n", 10 * pad));
  const double err = std::fabs(field_x("") / far - 1), err_half = std::fabs(field_x(fmt::format("padding = {}\n", pad / 2)) / far - 1);
  std::printf("padding %.4g m: E_x against ten times the padding off by %.3g; with half of it %.3g\n", pad, err, err_half);
  EXPECT_LT(err, 2e-4);
  EXPECT_GT(err_half, 2e-3);
}

// Over a grounded floor the mesh's grid reaches up to the highest particle (in steps of a
// sixteenth of the box), then its padding, not to the top of the box: a bed in the lowest 12 mm
// of a 10 cm box sees, on the grid up to 12.5 mm, the field of the grid over the whole box to
// the accuracy, with fewer nodes.
TEST(Mesh, GridTopFollowsTheHighestParticle) {
  const Scenario sc = parse_scenario(periodic_mesh_box("[0.04, 0.02, 0.1]", "electrical = \"grounded\"\n"), "t");
  Particles p;
  Rng rng(13);
  int id = 0;
  for (int a = 0; a < 13; ++a)
    for (int b = 0; b < 6; ++b)
      for (int c = 0; c < 4; ++c)
        p.add(id++, 0, 0, {1.5e-3 + 3e-3 * a + 0.5e-3 * rng.uniform(), 1.5e-3 + 3e-3 * b + 0.5e-3 * rng.uniform(),
                           1.5e-3 + 3e-3 * c + 0.5e-3 * rng.uniform()}, {}, 0.5e-3, 1200, 1e-12 * (rng.uniform() - 0.3));
  const Particles copy = p;
  Simulation sim(sc, std::move(p));
  const MeshParameters followed = *sim.mesh_parameters();
  MeshParameters whole;
  const auto box = make_mesh_solver(sc, 0.5e-3, &whole, nullptr, 0, 0, 0.0, followed.cutoff);
  std::vector<Vec3> e;
  box->compute(copy, {{Vec3{}, Vec3{0, 0, 1}}}, e);
  const double err = relative_rms(sim.particles().efield, e);
  std::printf("grid up to %.4g m: %d nodes along z against %d for the whole box; relative rms %.3g\n", followed.cover,
              followed.nodes[2], whole.nodes[2], err);
  EXPECT_DOUBLE_EQ(followed.cover, 0.1 / 8);  // the highest particle is 12 mm up: two sixteenths of the box
  EXPECT_LT(followed.nodes[2], whole.nodes[2] / 2);
  EXPECT_LT(err, 1e-4);
}

TEST(Mesh, SameFieldOnAnyThreadCount) {
  // the slabs of the parallel spreading, the gather and the short range give the same bits on 1, 2 and 3 threads
  const Scenario sc = parse_scenario(charged_box("mesh", "", 3000, false), "t");
  std::vector<Vec3> field[3];
  for (int threads = 1; threads <= 3; ++threads) {
    omp_set_num_threads(threads);
    Simulation sim(sc);
    field[threads - 1] = sim.particles().efield;
  }
  omp_set_num_threads(2);
  for (int k = 1; k < 3; ++k) {
    ASSERT_EQ(field[k].size(), field[0].size());
    EXPECT_EQ(std::memcmp(field[k].data(), field[0].data(), field[0].size() * sizeof(Vec3)), 0) << k + 1 << " threads";
  }
}

TEST(Mesh, AConductingLidAboveAnInsulatingFloorMirrorsTheGroundedFloor) {
  // the lid an electrode at 0 V over an insulating floor: the mesh runs its lattice down from the lid.
  // Charges mirrored in z must feel the mirrored field of the grounded-floor box, open above
  auto text = [](bool lid) {
    return "[simulation]\ngravity = 0.0\ndt = 2e-7\n"
           "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
           "[container]\nsize = [0.04, 0.04, 0.02]\nmaterial = \"M\"\nside_electrical = \"insulating\"\n" +
           std::string(lid ? "electrical = \"insulating\"\nopen_top = false\n" : "electrical = \"grounded\"\nopen_top = true\n") +
           "[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 0\nradius = 0.5e-3\n[field]\nsolver = \"mesh\"\n" +
           std::string(lid ? "[[field.electrode]]\nface = \"z+\"\npotential = \"0 V\"\n" : "");
  };
  Particles floor, lid;
  Rng rng(5);
  for (int i = 0; i < 300; ++i) {
    // a jittered lattice 3.6 mm by 3.6 mm by 6 mm: no two spheres touch
    const Vec3 x{0.002 + 0.0036 * (i % 10) + 0.001 * (rng.uniform() - 0.5),
                 0.002 + 0.0036 * (i / 10 % 10) + 0.001 * (rng.uniform() - 0.5),
                 0.001 + 0.006 * (i / 100) + 0.001 * rng.uniform()};
    const double q = 1e-12 * (rng.uniform() - 0.3);
    floor.add(i, 0, 0, x, {}, 0.5e-3, 1200, q);
    lid.add(i, 0, 0, {x.x, x.y, 0.02 - x.z}, {}, 0.5e-3, 1200, q);
  }
  Simulation a(parse_scenario(text(false), "floor"), std::move(floor));
  Simulation b(parse_scenario(text(true), "lid"), std::move(lid));
  double num = 0, den = 0;
  for (std::size_t i = 0; i < 300; ++i) {
    const Vec3 ea = a.particles().efield[i], eb = b.particles().efield[i];
    num += norm2(Vec3{eb.x - ea.x, eb.y - ea.y, eb.z + ea.z});
    den += norm2(ea);
  }
  EXPECT_LT(std::sqrt(num / den), 1e-9);
  EXPECT_GT(den, 0.0);
}

// Issue 4: the far part may be refreshed every k steps while the short-range part
// is refreshed every step (field.short_range_interval = 1).
TEST(Mesh, ShortRangePartRefreshedBetweenWholeRefreshes) {
  auto run = [](int every, int near) {
    const std::string extra = "update_interval = " + std::to_string(every) +
                              "\nshort_range_interval = " + std::to_string(near) + "\n[placement]\ninitial_speed = \"5 m/s\"\n";
    auto sim = std::make_unique<Simulation>(parse_scenario(charged_box("mesh", extra, 600, true), "t"));
    for (int s = 0; s < 39; ++s) sim->step();  // step 39: no whole refresh since step 0 unless every = 1
    return sim;
  };
  const auto whole = run(1, 0), near = run(40, 1), stale = run(40, 0);
  const Particles &a = whole->particles(), &b = near->particles(), &c = stale->particles();
  std::vector<Vec3> near_a, near_b;
  for (std::size_t i = 0; i < a.size(); ++i) {
    near_a.push_back(a.efield[i] - a.efield_far[i]);
    near_b.push_back(b.efield[i] - b.efield_far[i]);
  }
  // the near part is today's; the far part is step 0's, the same as the stale run's
  EXPECT_LT(relative_rms(near_b, near_a), 1e-6);
  EXPECT_EQ(std::memcmp(b.efield_far.data(), c.efield_far.data(), b.size() * sizeof(Vec3)), 0);
  const double err_near = relative_rms(b.efield, a.efield), err_stale = relative_rms(c.efield, a.efield);
  std::printf("after 39 steps at 5 m/s: field error %.3g with the near part refreshed, %.3g without\n", err_near, err_stale);
  EXPECT_GT(err_stale, 0.0);
  EXPECT_LT(err_near, 0.5 * err_stale);
}

// The mesh's short-range part on its own, against the erfc sum written out:
// points inside the charges' box, their mirror points behind a grounded floor,
// and points beyond the box on every side (whose stencils are centred outside
// the kept cells). A candidate the stencil missed would cost a whole term.
TEST(Mesh, ShortRangePartAgreesWithTheErfcSumAnywhere) {
  const double rc = 4e-3, alpha = std::sqrt(-std::log(1e-4)) / rc;  // 8 radii, as by default
  PeriodicAxes axes;  // none periodic
  ShortRangeField sr(rc, alpha, axes);
  Particles p;
  Rng rng(11);
  // spheres of 0.5 mm on a jittered lattice, no two closer than a diameter (where the table holds 1e-5)
  int id = 0;
  for (int c = 0; c < 7; ++c)
    for (int b = 0; b < 11; ++b)
      for (int a = 0; a < 14; ++a) {
        const Vec3 at{1.1e-3 * a + 0.05e-3 * rng.uniform(), 1.1e-3 * b + 0.05e-3 * rng.uniform(),
                      0.6e-3 + 1.1e-3 * c + 0.05e-3 * rng.uniform()};
        p.add(id++, 0, 0, at, Vec3{}, 0.5e-3, 1000, (rng.uniform() - 0.4) * 1e-12);
      }
  const std::size_t charges = p.size();
  // and uncharged points around the charges' box: below the floor, above, beside, beyond a corner, far away
  const std::vector<Vec3> extra = {{8e-3, 6e-3, -0.3e-3}, {8e-3, 6e-3, 9e-3}, {-2e-3, 6e-3, 3e-3},
                                   {16e-3, 12.5e-3, 8e-3}, {7e-3, -2.5e-3, 3e-3}, {0.2, 0.2, 0.2}};
  for (const Vec3 &x : extra) p.add(id++, 0, 0, x, Vec3{}, 0.5e-3, 1000, 0);
  const std::vector<ConductingPlane> floor = {{Vec3{0, 0, 0}, Vec3{0, 0, 1}}};
  std::vector<Vec3> e(p.size(), Vec3{}), ref(p.size(), Vec3{});
  sr.add(p, floor, e);
  auto erfc_field = [&](const Vec3 &y, const Vec3 &x, double q) {
    const Vec3 d = y - x;
    const double r = std::sqrt(norm2(d));
    if (r == 0 || r >= rc) return Vec3{};
    const double k = (std::erfc(alpha * r) / r + 2 * alpha / std::sqrt(M_PI) * std::exp(-alpha * alpha * r * r)) / (r * r);
    return (kCoulomb * q * k) * d;
  };
  double worst = 0;  // the error against the sum of the terms' sizes (the table's relative error)
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 y = p.x[i], mirror{y.x, y.y, -y.z};
    double size = 0;
    for (std::size_t j = 0; j < p.size(); ++j) {
      const Vec3 s = erfc_field(y, p.x[j], p.charge[j]), m = erfc_field(mirror, p.x[j], p.charge[j]);
      ref[i] += s - Vec3{m.x, m.y, -m.z};  // the image of q_j is -q_j at (x, y, -z)
      size += std::sqrt(norm2(s)) + std::sqrt(norm2(m));
    }
    if (size > 0) worst = std::max(worst, std::sqrt(norm2(e[i] - ref[i])) / size);
  }
  std::printf("short-range part against the erfc sum: %.2e of the terms' size (kernel degree %d)\n", worst,
              sr.kernel_fit().degree);
  EXPECT_LT(worst, 1e-6);  // the linear table before held 1e-5
  // the points beyond the box feel something (they are within r_c of charges), the far one nothing
  for (std::size_t k = 0; k + 1 < extra.size(); ++k) EXPECT_GT(norm2(ref[charges + k]), 0) << k;
  EXPECT_EQ(norm2(e.back()), 0);
  // the sum with AVX2 and the sum one lane at a time (what runs without AVX-512, or without either)
  // give the same bits
  for (const auto path : {ShortRangeField::Sum::Avx2, ShortRangeField::Sum::OneLaneAtATime}) {
    std::vector<Vec3> other(p.size(), Vec3{});
    sr.use_sum(path);
    sr.add(p, floor, other);
    EXPECT_EQ(std::memcmp(other.data(), e.data(), e.size() * sizeof(Vec3)), 0) << static_cast<int>(path);
  }
}

// Each code of the short-range sum (AVX-512, AVX2, one lane at a time: as many as this processor
// runs), and of its gradient, gives the same bits at every degree of the kernel's polynomials, from field.accuracy = 0.1
// to 1e-10, over a charged cloud with a grounded floor (its images).
TEST(Mesh, EveryCodeOfTheShortRangeSumGivesTheSameBitsAtEveryDegree) {
  Particles p;
  Rng rng(3);
  for (int k = 0; k < 1500; ++k)
    p.add(k, 0, 0, Vec3{12e-3 * rng.uniform(), 12e-3 * rng.uniform(), 0.5e-3 + 6e-3 * rng.uniform()}, Vec3{}, 0.5e-3,
          1000, (rng.uniform() - 0.4) * 1e-12);
  const std::vector<ConductingPlane> floor = {{Vec3{0, 0, 0}, Vec3{0, 0, 1}}};
  const double rc = 4e-3;
  std::set<int> degrees;
  for (double acc : {0.1, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10}) {
    ShortRangeField sr(rc, std::sqrt(-std::log(acc)) / rc, PeriodicAxes{});
    degrees.insert(sr.kernel_fit().degree);
    std::vector<Vec3> fastest(p.size(), Vec3{});
    sr.add(p, floor, fastest);
    EXPECT_GT(norm2(fastest[0]), 0);
    // the gradient too (AVX-512 where the processor runs it, else one lane at a time)
    std::vector<std::size_t> all(p.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    sr.use_sum(ShortRangeField::Sum::Fastest);
    std::vector<Sym3> grad_fastest(p.size());
    sr.add_gradient(p.x, floor, grad_fastest, all);
    EXPECT_NE(grad_fastest[0].xx, 0);
    for (const auto path : {ShortRangeField::Sum::Avx2, ShortRangeField::Sum::OneLaneAtATime}) {
      std::vector<Vec3> other(p.size(), Vec3{});
      sr.use_sum(path);
      sr.add(p, floor, other);
      EXPECT_EQ(std::memcmp(other.data(), fastest.data(), fastest.size() * sizeof(Vec3)), 0)
          << "accuracy " << acc << ", code " << static_cast<int>(path);
      std::vector<Sym3> grad(p.size());
      sr.add_gradient(p.x, floor, grad, all);
      EXPECT_EQ(std::memcmp(grad.data(), grad_fastest.data(), grad.size() * sizeof(Sym3)), 0)
          << "gradient, accuracy " << acc << ", code " << static_cast<int>(path);
    }
  }
  EXPECT_GE(degrees.size(), 4u);  // (several degrees, the highest needing four vectors of coefficients)
  EXPECT_GT(*degrees.rbegin(), 8);
}

// The kernel's polynomials against the kernel itself, for splittings from field.accuracy = 0.1
// to 1e-10, at points other than those the fit was checked at: each t lands in the segment that
// holds it, with y in [-1, 1), and the relative error stays under 1e-6.
TEST(Mesh, TheShortRangeKernelsPolynomialsHoldTheKernel) {
  for (double acc : {0.1, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10}) {
    const double xi = std::sqrt(-std::log(acc));  // alpha r_c, with r_c = 1
    const auto kernel = [xi](double t) {
      const double r = std::sqrt(t);
      return (std::erfc(xi * r) / r + 2 * xi / std::sqrt(M_PI) * std::exp(-xi * xi * t)) / t;
    };
    const ErfcKernelFit fit = ErfcKernelFit::fit(kernel, 1e-6);
    EXPECT_LE(fit.degree, ErfcKernelFit::kMaxDegree);
    Rng rng(5);
    double worst = 0;
    for (int k = 0; k < 20000; ++k) {
      const double t = ErfcKernelFit::kLowest * std::pow(64.0, rng.uniform());  // log-uniform over [1/64, 1)
      double y;
      const int s = ErfcKernelFit::segment(t, y);
      ASSERT_GE(s, 0);
      ASSERT_LT(s, ErfcKernelFit::kSegments);
      ASSERT_GE(y, -1);
      ASSERT_LT(y, 1);
      worst = std::max(worst, std::fabs(fit.value(t) - kernel(t)) / kernel(t));
    }
    std::printf("accuracy %g: degree %d, worst relative error %.2e\n", acc, fit.degree, worst);
    EXPECT_LT(worst, 1e-6) << acc;
  }
}

// The default cut-off weighs the short-range sum (candidates as r_c^3 times the charges' density)
// against the grid (nodes as r_c^-3): denser charges take a shorter cut-off, a dilute cloud a long one
// (13.5 radii here), and 20000 grains settled by gravity a shorter one than the same spread through the box.
TEST(Mesh, TheDefaultCutOffFollowsTheChargesDensity) {
  const double r = 0.5e-3, v = 4.0 / 3.0 * M_PI * r * r * r;
  const Scenario gas = parse_scenario(charged_box("mesh", "", 5000, true), "gas");
  Scenario settled = gas;
  settled.gravity = 9.81;
  const double dilute = default_cutoff(gas, r, 5000, 5000 * v);
  const double dense = default_cutoff(gas, r, 200000, 200000 * v);
  const double spread = default_cutoff(gas, r, 20000, 20000 * v), bed = default_cutoff(settled, r, 20000, 20000 * v);
  std::printf("default cut-off in radii: 5000 spread %.1f, 200000 spread %.1f; 20000 spread %.1f, settled %.1f\n",
              dilute / r, dense / r, spread / r, bed / r);
  EXPECT_GE(dilute, 12 * r);
  EXPECT_LE(dilute, 16 * r);
  EXPECT_LT(dense, dilute);
  EXPECT_GE(dense, 5 * r);
  EXPECT_LT(bed, spread);
  // the choice leaves the accuracy to field.accuracy: at the default cut-off the mesh agrees with the direct sum
  // (Mesh.AgreesWithTheDirectSum* run with it)
}

// field.accuracy holds below the default, between grounded plates where the direct sum's images
// converge: the error of N reflections falls as 1 / N^2 (60 of them carry 1e-4 of the field
// here, 200 about 1e-5), so the reference is the sum over 100 and 200 extrapolated,
// (4 E_200 - E_100) / 3. The mesh's rms error is about 3 times the accuracy asked at the
// default (1e-4, as calibrated) and at 1e-6.
TEST(Mesh, ReachesTheAskedAccuracyBetweenGroundedPlates) {
  const int n = 2000;
  Simulation s100(parse_scenario(charged_box("direct", "image_order = 100\n", n, true), "t"));
  Simulation s200(parse_scenario(charged_box("direct", "image_order = 200\n", n, true), "t"));
  std::vector<Vec3> ref(s200.particles().size());
  for (std::size_t i = 0; i < ref.size(); ++i)
    ref[i] = (4.0 * s200.particles().efield[i] - s100.particles().efield[i]) * (1.0 / 3.0);
  const double truncation = relative_rms(s200.particles().efield, ref);
  std::printf("direct, 200 reflections against the extrapolated sum: %.3g\n", truncation);
  for (double acc : {1e-4, 1e-6}) {
    Simulation sm(parse_scenario(charged_box("mesh", fmt::format("accuracy = {}\n", acc), n, true), "t"));
    const double err = relative_rms(sm.particles().efield, ref);
    std::printf("mesh at accuracy %g: relative rms field error %.3g\n", acc, err);
    EXPECT_LT(err, 4 * acc) << acc;
  }
}

// The field's gradient, which takes the field of the others to the contact points
// (charging/contact_field.hpp): the mesh's (second derivatives of its B-splines, the erfc
// part's kernel slope, less each charge's own smeared part) against the direct sum's.
TEST(Mesh, GivesTheFieldsGradientOfTheDirectSum) {
  const int n = 1500;
  const std::string charging = "[charging]\nenabled = true\n";
  for (bool closed : {true, false}) {
    Simulation sd(parse_scenario(charged_box("direct", "image_order = 60\n" + charging, n, closed), "t"));
    Simulation sm(parse_scenario(charged_box("mesh", charging, n, closed), "t"));
    const auto &gd = sd.particles().efield_grad, &gm = sm.particles().efield_grad;
    ASSERT_EQ(gd.size(), gm.size());
    double num = 0, den = 0;
    const auto f2 = [](const Sym3 &g) {
      return g.xx * g.xx + g.yy * g.yy + g.zz * g.zz + 2 * (g.xy * g.xy + g.xz * g.xz + g.yz * g.yz);
    };
    for (std::size_t i = 0; i < gd.size(); ++i) {
      num += f2(gm[i] - gd[i]);
      den += f2(gd[i]);
    }
    const double err = std::sqrt(num / den);
    std::printf("mesh vs direct, %d charges%s: relative rms gradient error %.3g\n", n,
                closed ? " between grounded plates" : " above a grounded floor", err);
    EXPECT_GT(den, 0);
    EXPECT_LT(err, 1e-3) << closed;
  }
}
