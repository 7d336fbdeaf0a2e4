// docs/model.md section 5, electrodes on any face: the tabulated unit-potential
// field of a face against closed forms (a strip beside grounded faces; the
// centre of a cube at one sixth of the potential of one face), superposition
// (all six faces at V leave no field), the layouts with no face refused, and a
// charge pushed by the non-uniform field.
#include <gtest/gtest.h>

#include <cmath>

#include "field/electrodes.hpp"
#include "field/face_field.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

BoxFaces all_grounded(Vec3 size) {
  BoxFaces b;
  b.size = size;
  for (auto &axis : b.face) axis[0] = axis[1] = FaceCondition::Grounded;
  return b;
}

std::string box(const std::string &container, const std::string &field) {
  return "[simulation]\ngravity = 0.0\ndt = 1e-6\n"
         "[[material]]\nname = \"M\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.35\n"
         "[container]\nmaterial = \"M\"\n" + container +
         "\n[[species]]\nname = \"S\"\nmaterial = \"M\"\ncount = 0\nradius = 1e-3\n[field]\n" + field;
}

}  // namespace

TEST(Electrodes, FaceBesideGroundedFacesMatchesTheStripClosedForm) {
  // x- at 1 V, the faces z = 0 and z = L grounded, periodic in y, the x+ face 5 L away (its effect
  // is exp(-5 pi) smaller): phi = (2/pi) atan(sin(pi z/L) / sinh(pi x/L)), the semi-infinite strip
  const double L = 0.02;
  BoxFaces b = all_grounded({5 * L, L, L});
  b.face[1][0] = b.face[1][1] = FaceCondition::Periodic;
  const UnitFaceField f(b, 0, 0);
  EXPECT_FALSE(f.uniform());
  for (double x : {0.25 * L, 0.5 * L, 1.0 * L, 2.0 * L})
    for (double z : {0.3 * L, 0.5 * L, 0.8 * L}) {
      const double a = M_PI * x / L, c = M_PI * z / L;
      const double phi = 2 / M_PI * std::atan(std::sin(c) / std::sinh(a));
      // E = -grad phi of the closed form
      const double den = std::sinh(a) * std::sinh(a) + std::sin(c) * std::sin(c);
      const double ex = 2 / L * std::sin(c) * std::cosh(a) / den;
      const double ez = -2 / L * std::cos(c) * std::sinh(a) / den;
      const Vec3 at{x, 0.3 * L, z};
      // the series itself (measured: 7e-9), and the table interpolated between its nodes (5e-3 and 6e-3:
      // trilinear between nodes 1.5 mm apart, where the field changes over L / pi = 6 mm)
      double p;
      Vec3 e;
      f.evaluate(at, p, e);
      EXPECT_NEAR(p, phi, 1e-6 * phi) << x / L << " " << z / L;
      EXPECT_NEAR(e.x, ex, 1e-6 * std::hypot(ex, ez)) << x / L << " " << z / L;
      EXPECT_NEAR(e.z, ez, 1e-6 * std::hypot(ex, ez)) << x / L << " " << z / L;
      EXPECT_NEAR(f.potential(at), phi, 1e-2 * phi) << x / L << " " << z / L;
      EXPECT_NEAR(f.field(at).x, ex, 1e-2 * std::hypot(ex, ez)) << x / L << " " << z / L;
      EXPECT_NEAR(f.field(at).z, ez, 1e-2 * std::hypot(ex, ez)) << x / L << " " << z / L;
      EXPECT_EQ(f.field(at).y, 0.0);
    }
}

TEST(Electrodes, CubeCentreIsAtASixthOfOneFace) {
  // by symmetry the six faces at 1 V together give 1 V everywhere: one face alone gives 1/6 at the centre,
  // and the six fields cancel inside
  const double L = 0.03;
  const BoxFaces b = all_grounded({L, L, L});
  const Vec3 centre{L / 2, L / 2, L / 2};
  double total = 0;
  Vec3 sum, sum_off;
  const Vec3 off{0.3 * L, 0.6 * L, 0.45 * L};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const UnitFaceField f(b, axis, side);
      EXPECT_NEAR(f.potential(centre), 1.0 / 6, 1e-4) << axis << side;
      total += f.potential(off);
      sum += f.field(centre);
      sum_off += f.field(off);
      // the field at the centre points away from the face at 1 V
      EXPECT_GT(f.field(centre)[axis] * (side == 0 ? 1 : -1), 0.0);
    }
  EXPECT_NEAR(total, 1.0, 1e-3);
  EXPECT_LT(norm(sum), 1e-6 / L);
  EXPECT_LT(norm(sum_off), 1e-2 / L);
}

TEST(Electrodes, OppositeInsulatingFaceCarriesThePotentialAcross) {
  // an electrode facing an insulating face, insulating sides: no field, the potential everywhere
  BoxFaces b = all_grounded({0.02, 0.02, 0.01});
  for (int a = 0; a < 3; ++a) b.face[a][0] = b.face[a][1] = FaceCondition::Insulating;
  b.face[2][0] = FaceCondition::Grounded;
  const UnitFaceField f(b, 2, 0);
  EXPECT_TRUE(f.uniform());
  EXPECT_EQ(norm(f.field({0.01, 0.01, 0.005})), 0.0);
  EXPECT_DOUBLE_EQ(f.potential({0.01, 0.01, 0.008}), 1.0);
}

TEST(Electrodes, FacesThatAreNotThereAreRefused) {
  const std::string periodic = box("size = [0.02, 0.02, 0.02]\nperiodic = [\"x\"]\nopen_top = false",
                                   "[[field.electrode]]\nface = \"x+\"\npotential = \"1 kV\"\n");
  const std::string open = box("size = [0.02, 0.02, 0.02]\nopen_top = true",
                               "[[field.electrode]]\nface = \"z+\"\npotential = \"1 kV\"\n");
  for (const auto &[text, words] : {std::pair{periodic, "periodic along x"}, std::pair{open, "top is open"}}) {
    try {
      Simulation sim(parse_scenario(text, "t.toml"));
      FAIL() << "expected an error";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find("t.toml:"), std::string::npos) << e.what();
      EXPECT_EQ(e.key(), "field.electrode[0].face");
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
}

TEST(Electrodes, AChargeFollowsTheFieldOfAnElectrodeBesideGroundedWalls) {
  // the lid at 10 kV, the floor and the sides grounded: off-centre the field has a sideways part,
  // and a charge there is pushed by q E(x) (here, with E from the same table)
  const std::string text = box("size = [0.04, 0.04, 0.02]\nopen_top = false\nside_electrical = \"grounded\"",
                               "[[field.electrode]]\nface = \"z+\"\npotential = \"10 kV\"\n");
  const Scenario sc = parse_scenario(text, "t");
  const double q = 1e-11;
  Particles p;
  p.add(0, 0, 0, {0.008, 0.02, 0.012}, {}, 1e-3, 1200, q);
  Simulation sim(sc, std::move(p));
  const Vec3 e = sim.external_field({0.008, 0.02, 0.012});
  EXPECT_LT(e.z, 0.0);  // from the lid down
  EXPECT_LT(e.x, -0.05 * std::fabs(e.z));  // towards the grounded x- wall nearby
  // the lid's potential, away from its edges (on the face itself the series of a step converges as 1 / modes)
  EXPECT_NEAR(sim.external_potential({0.02, 0.02, 0.02}), 1e4, 200.0);
  EXPECT_NEAR(sim.external_potential({0.02, 0.02, 0.0}), 0.0, 1e-9);
  sim.step();
  EXPECT_NEAR(sim.particles().f[0].x, q * e.x, 1e-9 * std::fabs(q * e.x));
  EXPECT_NEAR(sim.particles().f[0].z, q * e.z, 1e-9 * std::fabs(q * e.z));
}
