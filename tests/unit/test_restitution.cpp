#include <gtest/gtest.h>

#include <cmath>

#include "laws/restitution.hpp"

using namespace tribo;

TEST(Restitution, ElasticHasNoDamping) {
  EXPECT_EQ(alpha_for_restitution(kHertzDamping, 1.0), 0.0);
  EXPECT_NEAR(restitution_for_alpha(kHertzDamping, 0.0), 1.0, 1e-6);
  EXPECT_NEAR(restitution_for_alpha(kLinearDamping, 0.0), 1.0, 1e-6);
}

TEST(Restitution, LinearMatchesClosedForm) {
  // x'' + alpha x' + x = 0 from x = 0, x' = 1: x = exp(-z t) sin(w t) / w, z = alpha / 2, w = sqrt(1 - z^2).
  // The force x + alpha x' reaches zero at tan(w t*) = -alpha w / (1 - alpha^2 / 2); then the clamp
  // frees the sphere, which leaves at the speed it had: e = -x'(t*).
  for (double alpha : {0.05, 0.2, 0.5, 1.0}) {
    const double z = alpha / 2, w = std::sqrt(1 - z * z);
    const double t = (M_PI - std::atan(alpha * w / (1 - alpha * alpha / 2))) / w;
    const double e = -std::exp(-z * t) * (std::cos(w * t) - z * std::sin(w * t) / w);
    EXPECT_NEAR(restitution_for_alpha(kLinearDamping, alpha), e, 1e-6) << "alpha = " << alpha;
    // and it differs from the unclamped exp(-pi z / w), so the clamp is really there
    EXPECT_GT(e - std::exp(-M_PI * z / w), 1e-4);
  }
}

TEST(Restitution, CalibrationInvertsTheCollision) {
  for (auto law : {kHertzDamping, kLinearDamping})
    for (double e : {0.1, 0.3, 0.5, 0.8, 0.95, 0.99}) {
      const double alpha = alpha_for_restitution(law, e);
      EXPECT_GT(alpha, 0);
      EXPECT_NEAR(restitution_for_alpha(law, alpha), e, 1e-6) << "p = " << law.p << " e = " << e;
    }
}

TEST(Restitution, ClampNeedsMoreDampingThanLiggghtsForm) {
  // LIGGGHTS' hertz damping, gamma_n = 2 sqrt(5/6) |beta| sqrt(2 E* sqrt(R* delta) m*), is exact for the
  // law that allows tension. In this code's form it reads alpha_L = 2 sqrt(5/6) |beta| sqrt(3/2). The
  // no-tension clamp removes the attractive tail, so alpha_L gives more bounce than asked and the
  // calibrated alpha must be larger.
  for (double e : {0.3, 0.5, 0.8}) {
    const double beta = std::log(e) / std::sqrt(std::log(e) * std::log(e) + M_PI * M_PI);
    const double alpha_l = 2 * std::sqrt(5.0 / 6.0) * std::fabs(beta) * std::sqrt(1.5);
    EXPECT_GT(restitution_for_alpha(kHertzDamping, alpha_l), e);
    EXPECT_GT(alpha_for_restitution(kHertzDamping, e), alpha_l);
    EXPECT_LT(alpha_for_restitution(kHertzDamping, e), 1.5 * alpha_l);
  }
}
