// Each law of the table (laws/registry.hpp) at one head-on contact of two
// equal spheres, against its closed form. The contact runs through the real
// path: the scenario names the law, make_pair_table() calibrates its damping,
// and the batch kernel gives the force; the relative motion is integrated here
// with fine fourth-order Runge-Kutta steps. A law without a ClosedForm below
// does not compile.
//
// tests/physics/test_collision.cpp checks the same Hertz figures through a whole
// simulation, to 1 %; this one asks 1e-5 of each law alone, and adds the linear law.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <tuple>

#include "laws/registry.hpp"
#include "contact/pair_batch.hpp"
#include "contact/pair_material.hpp"
#include "helpers.hpp"
#include "scenario/schema.hpp"

using namespace tribo;

namespace {

const double kE = 2.4e9, kNu = 0.35, kRho = 1200, kR = 1.5e-3, kV = 1.0;
const double kStiffness = 1e5;  // N/m, for the laws that take contact.stiffness

double mass() { return kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR; }
double m_star() { return 0.5 * mass(); }
double r_star() { return 0.5 * kR; }
double e_star() { return kE / (2 * (1 - kNu * kNu)); }

// The closed form of each law; the primary template has no body on purpose.
template <typename Law>
struct ClosedForm;

struct Impact {
  double peak_overlap = 0, contact_time = 0, restitution = 0;
};

// Hertz (Johnson 1985), undamped: delta_max from the energy, and
// t_c = 2 delta_max / v int_0^1 dx / sqrt(1 - x^5/2) = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
template <>
struct ClosedForm<HertzMindlin> {
  static std::string parameters() { return ""; }
  static void check_undamped(const Impact &c) {
    const double delta_max = std::pow(15 * m_star() * kV * kV / (16 * e_star() * std::sqrt(r_star())), 0.4);
    const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);  // (2/5) B(2/5, 1/2)
    const double t_c = 2 * integral * delta_max / kV;
    EXPECT_NEAR(t_c / std::pow(m_star() * m_star() / (r_star() * e_star() * e_star() * kV), 0.2), 2.868, 1e-3);
    std::printf("  / closed form: peak overlap %.7f, contact time %.7f\n", c.peak_overlap / delta_max, c.contact_time / t_c);
    EXPECT_NEAR(c.peak_overlap / delta_max, 1.0, 1e-5);
    EXPECT_NEAR(c.contact_time / t_c, 1.0, 1e-5);
    EXPECT_NEAR(c.restitution, 1.0, 1e-6);
  }
  // the damped Hertz collision has no closed form: the restitution test below holds it to the calibration
  static void check_damped(const Impact &, double) {}
};

// Linear spring-dashpot: delta = v / w_d exp(-g t / 2) sin(w_d t), w_d = sqrt(k / m* - (g / 2)^2),
// g = eta / m* = alpha sqrt(k / m*), while the force k delta + eta delta' is positive. It reaches zero
// (delta'' = 0) before delta does; from there the spheres part at constant speed (no tension).
template <>
struct ClosedForm<LinearSpringDashpot> {
  static std::string parameters() { return "stiffness = " + test::num(kStiffness) + "\n"; }
  static void check_undamped(const Impact &c) {
    const double w = std::sqrt(kStiffness / m_star());
    std::printf("  / closed form: peak overlap %.7f, contact time %.7f\n", c.peak_overlap / (kV / w),
                c.contact_time / (std::numbers::pi / w));
    EXPECT_NEAR(c.peak_overlap / (kV / w), 1.0, 1e-5);
    EXPECT_NEAR(c.contact_time / (std::numbers::pi / w), 1.0, 1e-5);
    EXPECT_NEAR(c.restitution, 1.0, 1e-6);
  }
  static void check_damped(const Impact &c, double alpha) {
    const double w0 = std::sqrt(kStiffness / m_star()), a = 0.5 * alpha * w0;
    const double wd = std::sqrt(w0 * w0 - a * a);
    auto delta = [&](double t) { return kV / wd * std::exp(-a * t) * std::sin(wd * t); };
    auto speed = [&](double t) { return kV / wd * std::exp(-a * t) * (wd * std::cos(wd * t) - a * std::sin(wd * t)); };
    const double t_peak = std::atan2(wd, a) / wd;
    const double t_free = std::atan2(2 * a * wd, a * a - wd * wd) / wd;  // the force reaches zero
    const double restitution = -speed(t_free) / kV, t_end = t_free + delta(t_free) / -speed(t_free);
    std::printf("  / closed form: peak overlap %.7f, contact time %.7f, restitution %.7f\n",
                c.peak_overlap / delta(t_peak), c.contact_time / t_end, c.restitution / restitution);
    EXPECT_NEAR(c.peak_overlap / delta(t_peak), 1.0, 1e-5);
    EXPECT_NEAR(c.contact_time / t_end, 1.0, 1e-5);
    EXPECT_NEAR(c.restitution / restitution, 1.0, 1e-5);
    EXPECT_LT(t_free, std::numbers::pi / wd);  // the clamp matters here
  }
};

template <typename Law>
Scenario scenario(double restitution) {
  const std::string contact = "[contact]\nmodel = \"" + std::string(Law::name) + "\"\nrestitution = " +
                              test::num(restitution) + "\n" + ClosedForm<Law>::parameters();
  return parse_scenario(test::base_scenario(kE, kNu, kRho, kR, contact), "t", {"simulation.dt=1e-7"});
}

// The two spheres meet at zero overlap with closing speed kV and part again.
template <typename Law>
Impact collide(const PairMaterial &pm, double t_estimate) {
  PairBatch b{};  // every array zero: no sideways motion, no spin, no elongation
  b.n = 1;
  b.uniform = &pm;
  b.ri[0] = b.rj[0] = kR;
  b.mi[0] = b.mj[0] = mass();
  // the relative acceleration s'' of the centres' distance s, the force on i along +x over m*
  auto accel = [&](double s, double u) {
    if (s > 2 * kR) return 0.0;  // (at s = 2 R the linear dashpot already pushes)
    b.dx[0] = s;
    b.vx[0] = u;
    pair_forces<Law>(b, 1e-9);
    return b.fx[0] / m_star();
  };
  const double h = t_estimate / 20000;
  double s = 2 * kR, u = -kV, t = 0;
  Impact out;
  for (int step = 0; step < 100000; ++step) {
    const double k1s = u, k1u = accel(s, u);
    const double k2s = u + 0.5 * h * k1u, k2u = accel(s + 0.5 * h * k1s, k2s);
    const double k3s = u + 0.5 * h * k2u, k3u = accel(s + 0.5 * h * k2s, k3s);
    const double k4s = u + h * k3u, k4u = accel(s + h * k3s, k4s);
    const double s_new = s + h / 6 * (k1s + 2 * k2s + 2 * k3s + k4s);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    out.peak_overlap = std::max(out.peak_overlap, 2 * kR - s_new);
    if (s_new >= 2 * kR) {  // the overlap's zero, linearly between the steps
      out.contact_time = t + h * (2 * kR - s) / (s_new - s);
      out.restitution = u / kV;
      return out;
    }
    s = s_new;
    t += h;
  }
  ADD_FAILURE() << Law::name << ": the spheres did not part";
  return out;
}

ImpactEstimate impact_of_two_spheres() {
  ImpactEstimate c;
  c.m_star = m_star();
  c.r_star = r_star();
  c.e_star = e_star();
  c.stiffness = kStiffness;
  c.speed = kV;
  return c;
}

template <typename Table>
struct AsGtestTypes;
template <typename... L>
struct AsGtestTypes<std::tuple<L...>> {
  using type = ::testing::Types<L...>;
};

template <typename Law>
class OneContact : public ::testing::Test {};
TYPED_TEST_SUITE(OneContact, AsGtestTypes<ContactLawTable>::type);

}  // namespace

TYPED_TEST(OneContact, UndampedMatchesTheClosedFormAndTheStepsContactTime) {
  using Law = TypeParam;
  const Scenario sc = scenario<Law>(1.0);
  const PairTable table = make_pair_table(sc);
  EXPECT_EQ(table(0, 0).alpha, 0.0);
  const double t_c = Law::contact_time(impact_of_two_spheres());  // what the step is checked against
  const Impact c = collide<Law>(table(0, 0), t_c);
  std::printf("%s undamped: peak overlap %.6e m, contact time %.6e s (the step's estimate %.6e s)\n",
              Law::name.data(), c.peak_overlap, c.contact_time, t_c);
  ClosedForm<Law>::check_undamped(c);
  EXPECT_NEAR(t_c / c.contact_time, 1.0, 1e-3) << Law::name;
}

TYPED_TEST(OneContact, DampedGivesTheCalibratedRestitution) {
  using Law = TypeParam;
  for (double e : {0.3, 0.8}) {
    const Scenario sc = scenario<Law>(e);
    const PairTable table = make_pair_table(sc);
    const PairMaterial &pm = table(0, 0);
    EXPECT_EQ(pm.alpha, alpha_for_restitution(Law::damping, e));
    const Impact c = collide<Law>(pm, Law::contact_time(impact_of_two_spheres()));
    std::printf("%s, e = %.1f: measured %.7f, contact time %.6e s\n", Law::name.data(), e, c.restitution,
                c.contact_time);
    EXPECT_NEAR(c.restitution / e, 1.0, 1e-5) << Law::name << " e = " << e;
    ClosedForm<Law>::check_damped(c, pm.alpha);
  }
}

TYPED_TEST(OneContact, TheScenarioNamesItAndItsKeys) {
  using Law = TypeParam;
  EXPECT_EQ(scenario<Law>(0.8).contact.model, Law::model);
  EXPECT_EQ(&contact_law(Law::model), find_contact_law(Law::name));
  EXPECT_NE(find_key("contact.model")->choices.find(Law::name), std::string_view::npos);
  for (const LawParameter &key : Law::parameters) {
    ASSERT_NE(find_key(key.key), nullptr) << key.key;
    // without it the scenario is refused, at contact.model, naming the key
    const std::string contact = "[contact]\nmodel = \"" + std::string(Law::name) + "\"\n";
    try {
      (void)parse_scenario(test::base_scenario(kE, kNu, kRho, kR, contact), "t.toml");
      ADD_FAILURE() << Law::name << " without " << key.key;
    } catch (const Error &err) {
      EXPECT_EQ(err.key(), key.key);
      EXPECT_NE(err.message().find("needs " + std::string(key.key)), std::string::npos) << err.message();
      EXPECT_EQ(err.place().file, "t.toml");
      EXPECT_GT(err.place().line, 0);
    }
  }
}

TEST(ContactLawTable, TheSchemasChoicesAreTheTablesNamesInOrder) {
  std::string names;
  for (const ContactLawInfo &law : kContactLaws) {
    if (!names.empty()) names += '|';
    names += law.name;
  }
  EXPECT_EQ(find_key("contact.model")->choices, names);
  EXPECT_EQ(names, "hertz-mindlin|linear");
}
