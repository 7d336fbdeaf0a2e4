// docs/model.md section 9, checks 7 and 8, and the field at contacts: parallel-plate
// electrodes, the image force of a grounded plane, two grounded plates against
// their image series, Newton's third law of the direct sum, and a third
// particle's field changing what a contact exchanges.
#include <gtest/gtest.h>

#include <cmath>

#include "charging/charging_law.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

const double kEps0 = 8.8541878128e-12, kR = 1.5e-3;

// A box 20 mm high, grounded floor (and lid when closed), insulating sides; `extra` adds keys.
std::string plates(const std::string &extra, bool closed = true, const std::string &solver = "direct") {
  return "[simulation]\ngravity = 0.0\ndt = 1e-6\n"
         "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
         "[container]\nsize = [0.2, 0.2, 0.02]\norigin = [-0.1, -0.1, 0.0]\nmaterial = \"M\"\n"
         "electrical = \"grounded\"\nside_electrical = \"insulating\"\nopen_top = " +
         std::string(closed ? "false" : "true") +
         "\n[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 0\nradius = 1.5e-3\n"
         "[field]\nsolver = \"" + solver + "\"\n" + extra;
}

Particles one_charge(double z, double q, Vec3 v = {}) {
  Particles p;
  p.add(0, 0, 0, {0, 0, z}, v, kR, 1200, q);
  return p;
}

}  // namespace

TEST(Field, ParallelPlatesGiveVOverD) {
  const double V = 1e4, d = 0.02, q = 1e-11;
  const Scenario sc = parse_scenario(plates("[[field.electrode]]\nface = \"z+\"\npotential = \"10 kV\"\n", true, "none"), "t");
  Simulation sim(sc, one_charge(0.01, q));
  EXPECT_NEAR(sim.external_field({0, 0, 0.01}).z / (-V / d), 1.0, 1e-12);
  EXPECT_EQ(sim.external_field({0, 0, 0.01}).x, 0.0);
  // a charge between them accelerates at q E / m
  const double m = sim.particles().mass[0];
  while (sim.time() < 2e-3 - 1e-12) sim.step();
  EXPECT_NEAR(sim.particles().v[0].z / (q * (-V / d) / m * sim.time()), 1.0, 1e-6);
  // both plates as electrodes, and a potential that changes in time
  const Scenario sine = parse_scenario(
      plates("[[field.electrode]]\nface = \"z-\"\npotential = \"2 kV\"\n"
             "[[field.electrode]]\nface = \"z+\"\npotential = { waveform = \"sine\", amplitude = \"10 kV\", frequency = \"50 Hz\" }\n",
             true, "none"),
      "t");
  Simulation s2(sine, one_charge(0.01, q));
  while (s2.time() < 5e-3 - 1e-12) s2.step();  // a quarter period: the lid is at 10 kV
  EXPECT_NEAR(s2.external_field({}).z / ((2e3 - 1e4) / d), 1.0, 1e-9);
}

TEST(Field, ImageForceOfAGroundedPlane) {
  const double q = 1e-11;
  for (double z : {1.05 * kR, 2 * kR, 5 * kR, 10 * kR}) {
    const Scenario sc = parse_scenario(plates("", false), "t");
    Simulation sim(sc, one_charge(z, q));
    const double expected = -q * q / (16 * M_PI * kEps0 * z * z);  // towards the plane
    std::printf("image force (direct) at z = %.2f R: F / theory = %.8f\n", z / kR, sim.particles().f[0].z / expected);
    EXPECT_NEAR(sim.particles().f[0].z / expected, 1.0, 0.01) << "z = " << z;
    EXPECT_NEAR(sim.particles().f[0].x, 0.0, 1e-9 * std::fabs(expected));
  }
}

TEST(Field, ChargeBetweenTwoGroundedPlatesMatchesTheImageSeries) {
  const double q = 1e-11, d = 0.02;
  // the image series of two plates at 0 and d: +q at 2nd + z0, -q at 2nd - z0, n in Z
  auto series = [&](double z0) {
    double f = 0;
    for (int n = -4000; n <= 4000; ++n) {
      const double zp = 2 * n * d + z0, zm = 2 * n * d - z0;
      if (n != 0) f += q * q / (4 * M_PI * kEps0) * (z0 - zp) / std::pow(std::fabs(z0 - zp), 3);
      f -= q * q / (4 * M_PI * kEps0) * (z0 - zm) / std::pow(std::fabs(z0 - zm), 3);
    }
    return f;
  };
  for (double z0 : {0.003, 0.006}) {
    const Scenario sc = parse_scenario(plates("image_order = 200\n"), "t");
    Simulation sim(sc, one_charge(z0, q));
    std::printf("two grounded plates: F / image series = %.6f at z = %.3f m\n", sim.particles().f[0].z / series(z0), z0);
    EXPECT_NEAR(sim.particles().f[0].z / series(z0), 1.0, 0.01) << z0;
  }
  // midway the pulls of the two plates cancel
  const Scenario sc = parse_scenario(plates("image_order = 200\n"), "t");
  Simulation mid(sc, one_charge(d / 2, q));
  EXPECT_LT(std::fabs(mid.particles().f[0].z), 1e-6 * q * q / (16 * M_PI * kEps0 * std::pow(d / 2, 2)));
}

TEST(Field, DirectSumKeepsNewtonsThirdLaw) {
  const Scenario sc = parse_scenario(plates("images = false\n"), "t");
  Particles p;
  for (int k = 0; k < 40; ++k)
    p.add(k, 0, 0, {0.005 * std::cos(k * 1.3), 0.005 * std::sin(k * 2.1), 0.004 + 0.0003 * k}, {}, 0.1e-3, 1200,
          (k % 3 - 1) * 1e-12 + 1e-13 * k);
  Simulation sim(sc, std::move(p));
  Vec3 total;
  double scale = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    total += sim.particles().f[i];
    scale += norm(sim.particles().f[i]);
  }
  EXPECT_LT(norm(total), 1e-13 * scale);
  EXPECT_GT(scale, 0);
}

TEST(Field, AThirdChargeShiftsWhatAContactExchangesAsItsFieldAtTheContactPoint) {
  // PA at -x and PC at +x collide at the origin; a charge Q at x = -D, a few radii out, makes a
  // field k Q / D^2 along +x at the contact point. It must change the exchange as a uniform field
  // of that size does. Its mean over the two centres is 11 % larger (3 (R/D)^2): the shift it gives
  // is 1.11 times the shift at the contact point.
  const std::string materials =
      "[simulation]\ngravity = 0.0\ndt = 2.5e-8\n"
      "[[material]]\nname = \"PA\"\ndensity = 1140\nyoungs_modulus = 2.7e9\npoisson_ratio = 0.39\nwork_function = \"4.3 eV\"\n"
      "[[material]]\nname = \"PC\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.37\nwork_function = \"4.8 eV\"\n"
      "[contact]\nrestitution = 1.0\nfriction = 0.0\n"
      "[container]\nsize = [1.0, 1.0, 1.0]\norigin = [-0.5, -0.5, -0.5]\nmaterial = \"PA\"\nelectrical = \"insulating\"\n"
      "[[species]]\nname = \"PA\"\nmaterial = \"PA\"\ncount = 0\nradius = 1.5e-3\n"
      "[[species]]\nname = \"PC\"\nmaterial = \"PC\"\ncount = 0\nradius = 1.5e-3\n"
      "[charging]\nenabled = true\n";
  const double D = 8e-3, Q = 1e-9;
  const double e_at_contact = kCoulomb * Q / (D * D);
  auto collide = [&](const Scenario &sc, bool with_q) {
    Particles p;
    p.add(0, 0, 0, {-kR - 5e-8, 0, 0}, {0.5, 0, 0}, kR, 1140, 0);
    p.add(1, 1, 1, {kR + 5e-8, 0, 0}, {-0.5, 0, 0}, kR, 1200, 0);
    if (with_q) p.add(2, 0, 0, {-D, 0, 0}, {}, kR, 1e6, Q);  // heavy: it stays put
    Simulation sim(sc, std::move(p));
    for (int s = 0; s < 4000; ++s) sim.step();
    return sim.particles().charge[0];
  };
  const double by_uniform = collide(
      parse_scenario(materials + "[field]\nuniform = [" + test::num(e_at_contact) + ", 0, 0]\n", "t"), false);
  const double alone = collide(parse_scenario(materials, "t"), false);
  EXPECT_GT(std::fabs(by_uniform / alone - 1), 0.05);  // the field matters here
  // (the mesh in a box of 4 cm, insulating: free space, with a grid of some 60 nodes a side)
  const std::string small = [&] {
    std::string m = materials;
    const std::string big = "size = [1.0, 1.0, 1.0]\norigin = [-0.5, -0.5, -0.5]";
    return m.replace(m.find(big), big.size(), "size = [0.04, 0.04, 0.04]\norigin = [-0.02, -0.02, -0.02]");
  }();
  for (const char *solver : {"direct", "mesh"}) {
    const double by_charge =
        collide(parse_scenario((solver[0] == 'm' ? small : materials) + "[field]\nsolver = \"" + solver + "\"\n", "t"),
                true);
    const double shift_ratio = (by_charge - alone) / (by_uniform - alone);
    std::printf("third charge at %.2f R, %s: shift / shift of a uniform field = %.5f\n", D / kR, solver, shift_ratio);
    EXPECT_NEAR(shift_ratio, 1.0, 0.01) << solver;
  }
}

namespace {

// The box of `plates` (floor grounded or insulating, open top), with a free wall at z = 5 mm.
std::string free_wall(const std::string &solver, const std::string &floor, const std::string &wall_kind,
                      const std::string &normal = "[0, 0, 1]") {
  std::string s = plates("", false, solver);
  const auto at = s.find("electrical = \"grounded\"\n");
  s.replace(at, std::string("electrical = \"grounded\"\n").size(), "electrical = \"" + floor + "\"\n");
  return s + "[[wall]]\nname = \"plate\"\npoint = [0, 0, 0.005]\nnormal = " + normal +
         "\nmaterial = \"M\"\nelectrical = \"" + wall_kind + "\"\n";
}

}  // namespace

TEST(Field, ImageForceOfAFreeGroundedWall) {
  // 3 mm above a free grounded plane: the image force -q^2 / (16 pi eps0 z^2), whether the box's
  // floor behind the plane is insulating or grounded (then screened by the plane)
  const double q = 1e-11, z = 3e-3;
  const double expected = -q * q / (16 * M_PI * kEps0 * z * z);
  for (const char *floor : {"insulating", "grounded"}) {
    const Scenario sc = parse_scenario(free_wall("direct", floor, "grounded"), "t");
    Simulation sim(sc, one_charge(0.005 + z, q));
    std::printf("free grounded wall, %s floor: F / theory = %.8f\n", floor, sim.particles().f[0].z / expected);
    EXPECT_NEAR(sim.particles().f[0].z / expected, 1.0, 1e-6) << floor;
  }
  // an insulating free wall has no image
  const Scenario ins = parse_scenario(free_wall("direct", "insulating", "insulating"), "t");
  Simulation sim(ins, one_charge(0.005 + z, q));
  EXPECT_EQ(sim.particles().f[0].z, 0.0);
}

TEST(Field, AFreeGroundedWallTheSolverCannotImageIsRefused) {
  const auto refused = [](const std::string &text, const std::string &fragment) {
    const Scenario sc = parse_scenario(text, "t.toml");
    try {
      Simulation sim(sc, one_charge(0.008, 1e-11));
      ADD_FAILURE() << "accepted: " << fragment;
    } catch (const Error &e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
      EXPECT_NE(what.find("t.toml:"), std::string::npos) << what;  // at the wall's key
    }
  };
  refused(free_wall("mesh", "grounded", "grounded"), "takes only the container's faces as conductors");
  refused(free_wall("direct", "grounded", "grounded", "[0, 0.6, 0.8]"), "neither parallel nor perpendicular");
  // alone, a tilted grounded plane is imaged exactly
  const Scenario tilted = parse_scenario(free_wall("direct", "insulating", "grounded", "[0, 0.6, 0.8]"), "t");
  Simulation sim(tilted, one_charge(0.008, 1e-11));
  const double h = 0.003 * 0.8;  // the charge's distance from the tilted plane through (0, 0, 5 mm)
  const double expected = -1e-22 / (16 * M_PI * kEps0 * h * h);
  EXPECT_NEAR(dot(sim.particles().f[0], Vec3{0, 0.6, 0.8}) / expected, 1.0, 1e-6);
}

namespace {

// The 60 x 60 x 80 mm box with grounded floor and sides and an open top (the bundled bed's).
std::string grounded_box(const std::string &extra = "") {
  return "[simulation]\ngravity = 0.0\ndt = 1e-6\n"
         "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
         "[container]\nsize = [0.06, 0.06, 0.08]\nmaterial = \"M\"\nelectrical = \"grounded\"\n"
         "side_electrical = \"grounded\"\nopen_top = true\n"
         "[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 0\nradius = 1.5e-3\n"
         "[field]\nsolver = \"direct\"\n" + extra;
}

// The force on q at x in that box, summed here as a lattice of neutral cells: the images
// (sx x + 2 a L, sy y + 2 b L, sz z) of sign sx sy sz, cell (a, b) by cell (each a
// multipole of eight charges, whose sum converges absolutely).
double box_force_z(const Vec3 &x, double q) {
  const double L = 0.06;
  double f = 0;
  for (int a = -60; a <= 60; ++a)
    for (int b = -60; b <= 60; ++b)
      for (int sx : {1, -1})
        for (int sy : {1, -1})
          for (int sz : {1, -1}) {
            if (a == 0 && b == 0 && sx == 1 && sy == 1 && sz == 1) continue;  // the charge itself
            const Vec3 y{sx * x.x + 2 * a * L, sy * x.y + 2 * b * L, sz * x.z};
            const Vec3 d = x - y;
            f += sx * sy * sz * q * q / (4 * M_PI * kEps0) * d.z / std::pow(norm(d), 3);
          }
  return f;
}

}  // namespace

TEST(Field, DirectImagesAtDefaultSettingsInABoxWithOppositeGroundedFaces) {
  // a charge 10 R and 20 R above the floor: the screening of the grounded sides. One image per
  // face (the old default) is 28 % and 235 % off at the centre; the images chosen from
  // field.accuracy must be within 2e-3 of a free floor's image force
  const double q = 1e-11;
  for (double h : {10 * kR, 20 * kR})
    for (double x0 : {0.03, 0.01}) {
      const Vec3 x{x0, 0.03, h};
      const double exact = box_force_z(x, q), scale = q * q / (16 * M_PI * kEps0 * h * h);
      const auto charge_at = [&] {
        Particles p;
        p.add(0, 0, 0, x, {}, kR, 1200, q);
        return p;
      };
      Simulation at(parse_scenario(grounded_box(), "t"), charge_at());
      const double f = at.particles().f[0].z;
      std::printf("grounded box, h = %.0f R, x = %.0f mm: F / exact = %.5f (free floor's image: %.3f)\n", h / kR,
                  x0 * 1e3, f / exact, -scale / exact);
      EXPECT_LT(std::fabs(f - exact), 2e-3 * scale) << h << " " << x0;
      Simulation one(parse_scenario(grounded_box("image_order = 1\n"), "t"), charge_at());
      EXPECT_GT(std::fabs(one.particles().f[0].z - exact), 2e-2 * scale);  // the old default is far off
    }
  Particles p;
  p.add(0, 0, 0, {0.03, 0.03, 0.01}, {}, kR, 1200, q);
  const std::string report = Simulation(parse_scenario(grounded_box(), "t"), std::move(p)).field_report(1);
  EXPECT_NE(report.find("extrapolated (chosen)"), std::string::npos) << report;
}

TEST(Field, NoImageFallsOnTheChargeItself) {
  // A walk of ten reflections in a box's faces comes back to the charge, with round-off: that
  // must be seen as the charge, whatever rounding boundary lies between the two. This point,
  // a grain of a settled bed, lies 1e-17 m either side of a half nanometre from its walk's end.
  const std::vector<ConductingPlane> box{{{0, 0, 0}, {1, 0, 0}}, {{0.05, 0, 0}, {-1, 0, 0}}, {{0, 0, 0}, {0, 1, 0}},
                                         {{0, 0.05, 0}, {0, -1, 0}}, {{0, 0, 0}, {0, 0, 1}}};
  const Vec3 x{0.012413112899314611, 0.0029334644999999674, 0.0015139931789637455};
  const auto images = images_of(x, box, 16);
  double nearest = 1e300;
  for (const auto &im : images) nearest = std::min(nearest, norm(im.x - x));
  EXPECT_NEAR(nearest, 2 * 0.0015139931789637455, 1e-12);  // the floor's image
  EXPECT_EQ(images.size(), 1025u);  // (as many as for a point in general position)
}
