// The field of the other charges at a contact point (charging/contact_field.hpp)
// against the exact field of a third charge there, worked out here directly.
#include <gtest/gtest.h>

#include <cmath>

#include "charging/contact_field.hpp"

using namespace tribo;

namespace {

const double kR = 1.5e-3;

// The field at x of charge q at y, and its gradient, as the direct sum gives them at a centre.
CentreField field_of(double q, const Vec3 &y, const Vec3 &x, Sym3 &g) {
  g = coulomb_gradient(q, x - y);
  return {coulomb_field(q, x - y), &g};
}

}  // namespace

TEST(ContactField, PairTakesAThirdChargesFieldToTheContactPoint) {
  // grains of radii R and 0.6 R touching at the origin, a third charge Q at distance D in direction u
  const double ri = kR, rj = 0.6 * kR, Q = 1e-9;
  const Vec3 xi{-ri, 0, 0}, xj{rj, 0, 0};
  for (double D : {5 * kR, 10 * kR, 20 * kR})
    for (const Vec3 &u : {Vec3{-1, 0, 0}, Vec3{0.6, 0.8, 0}, Vec3{0, 0, 1}}) {
      const Vec3 y = D * u;
      const Vec3 exact = coulomb_field(Q, Vec3{} - y);
      Sym3 gi, gj;
      const CentreField at_i = field_of(Q, y, xi, gi), at_j = field_of(Q, y, xj, gj);
      const Vec3 hermite = pair_contact_field(at_i, 0, at_j, 0, xi - xj, ri);
      const Vec3 linear = pair_contact_field({at_i.e}, 0, {at_j.e}, 0, xi - xj, ri);
      const double err = norm(hermite - exact) / norm(exact), err_linear = norm(linear - exact) / norm(exact);
      // the interpolant's error is of order (R/D)^4, the linear one's (R/D)^2
      EXPECT_LT(err, 4.0 * std::pow(kR / D, 4)) << D / kR;
      EXPECT_LT(err, 0.1 * err_linear) << D / kR;
    }
}

TEST(ContactField, PairLeavesOutThePartnersOwnCharges) {
  // each centre's value holds the partner's Coulomb field: the result must not depend on the two charges
  const double ri = kR, rj = kR, qi = 3e-11, qj = -5e-11, Q = 1e-9;
  const Vec3 xi{-ri, 0, 0}, xj{rj, 0, 0}, y{0, 4 * kR, 2 * kR};
  Sym3 gi, gj;
  const CentreField alone_i = field_of(Q, y, xi, gi), alone_j = field_of(Q, y, xj, gj);
  const Vec3 bare = pair_contact_field(alone_i, 0, alone_j, 0, xi - xj, ri);
  Sym3 gi2 = gi, gj2 = gj;
  gi2 += coulomb_gradient(qj, xi - xj);
  gj2 += coulomb_gradient(qi, xj - xi);
  const CentreField with_i{alone_i.e + coulomb_field(qj, xi - xj), &gi2}, with_j{alone_j.e + coulomb_field(qi, xj - xi), &gj2};
  const Vec3 charged = pair_contact_field(with_i, qi, with_j, qj, xi - xj, ri);
  EXPECT_LT(norm(charged - bare), 1e-9 * norm(bare));
  const Vec3 flat = pair_contact_field({with_i.e}, qi, {with_j.e}, qj, xi - xj, ri);
  EXPECT_LT(norm(flat - pair_contact_field({alone_i.e}, 0, {alone_j.e}, 0, xi - xj, ri)), 1e-9 * norm(bare));
}

TEST(ContactField, WallStepsFromTheCentreAndLeavesOutTheGrainsOwnImage) {
  // a grounded plane z = 0 (normal +z), a grain of charge q at height dist, a third charge Q above it
  const double q = 4e-11, Q = 1e-9, dist = 0.98 * kR;
  const Vec3 x{0, 0, dist}, n{0, 0, 1}, contact{0, 0, 0};
  for (double D : {6 * kR, 12 * kR}) {
    const Vec3 y{0.5 * D, 0, D};
    // the third charge and its image -Q, and the grain's own image -q at -dist
    const Vec3 y_image{y.x, y.y, -y.z}, own_image{0, 0, -dist};
    Sym3 g = coulomb_gradient(Q, x - y);
    g += coulomb_gradient(-Q, x - y_image);
    g += coulomb_gradient(-q, x - own_image);
    const Vec3 e = coulomb_field(Q, x - y) + coulomb_field(-Q, x - y_image) + coulomb_field(-q, x - own_image);
    const double exact = dot(coulomb_field(Q, contact - y) + coulomb_field(-Q, contact - y_image), n);
    const double stepped = wall_contact_field_n({e, &g}, q, n, dist, true);
    const double at_centre = wall_contact_field_n({e}, q, n, dist, true);
    // at the centre the error is of order (dist/D)^2; the step leaves one of order (dist/D)^4
    EXPECT_LT(std::fabs(stepped - exact), 4 * std::pow(dist / D, 4) * std::fabs(exact)) << D / kR;
    EXPECT_LT(std::fabs(stepped - exact), 0.1 * std::fabs(at_centre - exact)) << D / kR;
    // an insulating wall: no images, the whole step
    const Vec3 e_free = coulomb_field(Q, x - y);
    Sym3 g_free = coulomb_gradient(Q, x - y);
    const double exact_free = dot(coulomb_field(Q, contact - y), n);
    const double free_step = wall_contact_field_n({e_free, &g_free}, q, n, dist, false);
    EXPECT_LT(std::fabs(free_step - exact_free), 0.2 * std::fabs(dot(e_free, n) - exact_free)) << D / kR;
  }
}
