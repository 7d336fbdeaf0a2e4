// When the granules' field is refreshed (src/field/refresh_criterion.hpp, docs/model.md
// "Refreshing the field"): the error model it rests on, calibrated here on a charged vibrated
// bed, and the field it keeps against a field refreshed every step.
#include <gtest/gtest.h>

#include "core/constants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "core/rng.hpp"
#include "field/refresh_criterion.hpp"
#include "io/binary.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

constexpr double kRadius = 0.5e-3;

// 500 charged grains of two materials thrown about at `speed` in a grounded, vibrating box with
// an open top (at 1 m/s a vibrated bed at its liveliest), and charging (sped up) where asked.
std::string vibrated_bed(bool charging, const std::string &field, const std::string &speed = "1 m/s") {
  return "[simulation]\ndt = 2e-7\nseed = 5\n"
         "[[material]]\nname = \"PA\"\ndensity = 1140\nyoungs_modulus = 2.7e9\npoisson_ratio = 0.39\n"
         "work_function = \"4.3 eV\"\n"
         "[[material]]\nname = \"PC\"\ndensity = 1200\nyoungs_modulus = 2.4e9\npoisson_ratio = 0.37\n"
         "work_function = \"4.8 eV\"\n"
         "[container]\nsize = [0.012, 0.012, 0.03]\nmaterial = \"PA\"\nelectrical = \"grounded\"\nopen_top = true\n"
         "[[container.vibration]]\ndirection = [0, 0, 1]\namplitude = \"0.3 mm\"\nfrequency = \"200 Hz\"\n"
         "[[species]]\nname = \"A\"\nmaterial = \"PA\"\ncount = 250\nradius = 0.5e-3\n"
         "initial_charge = \"0.2 pC\"\ninitial_charge_std = \"1 pC\"\n"
         "[[species]]\nname = \"C\"\nmaterial = \"PC\"\ncount = 250\nradius = 0.5e-3\n"
         "initial_charge = \"-0.2 pC\"\ninitial_charge_std = \"1 pC\"\n"
         "[placement]\ninitial_speed = \"" + speed + "\"\n"
         "[charging]\nenabled = " + std::string(charging ? "true" : "false") + "\nspeedup = 100.0\n"
         "[field]\nsolver = \"mesh\"\n" + field;
}

std::unique_ptr<Simulation> bed(bool charging, const std::string &field, const std::string &speed = "1 m/s") {
  return std::make_unique<Simulation>(parse_scenario(vibrated_bed(charging, field, speed), "bed"));
}

double relative_rms(const std::vector<Vec3> &a, const std::vector<Vec3> &ref) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    num += norm2(a[i] - ref[i]);
    den += norm2(ref[i]);
  }
  return std::sqrt(num / den);
}

// The largest stale field error over `steps` steps of `adaptive` against `every` (refreshed
// every step), stepped together from the same start.
double worst_error(Simulation &adaptive, Simulation &every, int steps) {
  double worst = 0;
  for (int s = 0; s < steps; ++s) {
    adaptive.step();
    every.step();
    worst = std::max(worst, relative_rms(adaptive.particles().efield, every.particles().efield));
  }
  return worst;
}

}  // namespace

// The error model: a field kept from step 0 while the bed moves on is off, in relative rms,
// by at most kStaleDisplacementError times the largest displacement since (in the container's
// frame) over 2 R_min, and by not much less at its worst (the coefficient is calibrated here:
// one ten times smaller, a limit ten times larger, fails).
TEST(FieldRefresh, StaleFieldErrorFollowsTheDisplacementAsCalibrated) {
  const auto sim = bed(false, "update_interval = 1\n");
  const Particles &p = sim->particles();
  const std::vector<Vec3> field0 = p.efield, x0 = p.x;
  const Vec3 frame0 = sim->motion().offset(sim->time());
  double worst_ratio = 0, last_error = 0, last_moved = 0;
  for (int s = 1; s <= 400; ++s) {
    sim->step();
    const Vec3 shift = sim->motion().offset(sim->time()) - frame0;
    double moved = 0;
    for (std::size_t i = 0; i < p.size(); ++i) moved = std::max(moved, norm(p.x[i] - shift - x0[i]));
    last_error = relative_rms(field0, p.efield);
    last_moved = moved / (2 * kRadius);
    worst_ratio = std::max(worst_ratio, last_error / last_moved);
  }
  std::printf("after 400 steps: largest displacement %.3g of 2 R, stale field error %.3g; worst error / "
              "(displacement / 2 R) %.3g against the model's %.3g\n",
              last_moved, last_error, worst_ratio, kStaleDisplacementError);
  EXPECT_GT(last_moved, 0.02);  // the bed moved far enough to measure
  EXPECT_LT(worst_ratio, kStaleDisplacementError);
  EXPECT_GT(worst_ratio, 0.25 * kStaleDisplacementError);
}

// The criterion at the default accuracy (1e-4) holds the field at the particles within 1e-3
// relative rms of a field refreshed every step, on the bed at 0.1 m/s, while refreshing far less
// often; the same criterion with its limits ten times larger (accuracy 1e-3) does not. (With
// charging on, the two runs' charges part at the first contact whose field differs, and the
// comparison would measure that; the charges' share is calibrated below.)
TEST(FieldRefresh, FieldStaysWithinAThousandthOfAnEveryStepField) {
  constexpr int kSteps = 400;
  const std::string speed = "0.1 m/s";
  const auto adaptive = bed(false, "", speed), every = bed(false, "update_interval = 1\n", speed);
  const double err = worst_error(*adaptive, *every, kSteps);
  const auto loose = bed(false, "accuracy = 1e-3\n", speed);
  const auto loose_every = bed(false, "accuracy = 1e-3\nupdate_interval = 1\n", speed);
  const double loose_err = worst_error(*loose, *loose_every, kSteps);
  std::printf("%d steps: %lld whole refreshes, worst field error %.3g; with the limits ten times larger %lld, %.3g\n",
              kSteps, static_cast<long long>(adaptive->field_refreshes()), err,
              static_cast<long long>(loose->field_refreshes()), loose_err);
  EXPECT_LT(err, 1e-3);
  EXPECT_LT(adaptive->field_refreshes(), kSteps / 4);
  EXPECT_GT(adaptive->field_refreshes(), 2);
  EXPECT_GT(loose_err, 1e-3);
}

// The charges' share of the model: grains at rest, their charges changed between two steps (all
// by 1 %, a tenth of them by a random 10 % of the rms, all by a random 3 %): the field is off by
// at most kStaleChargeError times the charges' rms change over their rms, and not much less.
TEST(FieldRefresh, StaleFieldErrorFollowsTheChargesChangeAsCalibrated) {
  const auto sim = bed(false, "update_interval = 1\n", "0 m/s");
  Particles &p = sim->particles();
  double q2 = 0;
  for (double q : p.charge) q2 += q * q;
  const double q_rms = std::sqrt(q2 / static_cast<double>(p.size()));
  Rng rng(17);
  double worst_ratio = 0, least_ratio = 1e300;
  for (int pattern = 0; pattern < 3; ++pattern) {
    const std::vector<Vec3> field0 = p.efield;
    const std::vector<double> q0 = p.charge;
    double dq2 = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double dq = pattern == 0 ? 0.01 * q0[i]
                        : pattern == 1 ? (i % 10 == 3 ? 0.1 * q_rms * rng.normal() : 0.0)
                                       : 0.03 * q0[i] * rng.normal();
      p.charge[i] += dq;
      dq2 += dq * dq;
    }
    sim->step();  // the grains stand still: the field changes with the charges alone
    const double ratio = relative_rms(p.efield, field0) / std::sqrt(dq2 / q2);
    std::printf("charge pattern %d: field error over the charges' relative rms change %.3g\n", pattern, ratio);
    worst_ratio = std::max(worst_ratio, ratio);
    least_ratio = std::min(least_ratio, ratio);
  }
  EXPECT_LT(worst_ratio, kStaleChargeError);
  EXPECT_GT(worst_ratio, 0.25 * kStaleChargeError);
  EXPECT_GT(least_ratio, 0.0);
}

// An explicit field.update_interval keeps its fixed steps: the start, then every 7th.
TEST(FieldRefresh, AnExplicitIntervalKeepsItsFixedSteps) {
  const auto sim = bed(true, "update_interval = 7\n");
  EXPECT_TRUE(sim->field_refresh().fixed());
  for (int s = 0; s < 70; ++s) sim->step();
  EXPECT_EQ(sim->field_refreshes(), 11);
}

// What the criterion measures: the displacement in the container's frame, exact sums of the
// charges' change, nothing at all while no grain is charged.
TEST(FieldRefresh, MeasuresDisplacementInTheFrameAndTheChargesChange) {
  Particles p;
  p.add(0, 0, 0, {0, 0, 0}, {}, kRadius, 1000, 1e-12);
  p.add(1, 0, 0, {1e-2, 0, 0}, {}, kRadius, 1000, -3e-12);
  p.resize(2);
  Domain d;
  d.lo = {-1, -1, -1};
  d.hi = {1, 1, 1};
  const RefreshLimits limits = refresh_limits(1e-4, kRadius);
  EXPECT_DOUBLE_EQ(limits.length, 2 * kRadius);
  EXPECT_NEAR(limits.displacement / limits.length, 5e-4 / kStaleDisplacementError, 1e-12);
  EXPECT_NEAR(limits.charge_change, 5e-4 / kStaleChargeError, 1e-15);
  FieldRefresh moving(std::nullopt, limits, true, false, 2), left(std::nullopt, limits, true, true, 2);
  const Vec3 frame0{0, 0, 1e-4};
  moving.mark(p, frame0);
  left.mark(p, frame0);
  const Comm &comm = Comm::world();
  // the bed carried along by the container: no displacement in its frame, unless a conductor stayed
  p.x[0].z += 2e-4;
  p.x[1].z += 2e-4;
  const Vec3 frame1{0, 0, 3e-4};
  EXPECT_NEAR(moving.measure(p, 2, d, frame1, comm).displacement, 0.0, 1e-15);
  EXPECT_NEAR(left.measure(p, 2, d, frame1, comm).displacement, 2e-4, 1e-15);
  EXPECT_TRUE(left.due(1, p, 2, d, frame1, comm));
  EXPECT_FALSE(moving.due(1, p, 2, d, frame1, comm));
  // a charge change of 1e-15 C against charges of rms sqrt(5) pC
  p.charge[1] += 1e-15;
  EXPECT_NEAR(moving.measure(p, 2, d, frame1, comm).charge_change, 1e-15 / std::sqrt(10e-24), 1e-8);
  p.charge[1] += 2e-15;
  EXPECT_TRUE(moving.due(1, p, 2, d, frame1, comm));
  // nothing charged then or now: the field is zero, nothing to refresh
  p.charge = {0, 0};
  moving.mark(p, frame1);
  p.x[0].x += 1e-3;
  EXPECT_FALSE(moving.due(1, p, 2, d, frame1, comm));
  // the first charge after an uncharged refresh
  p.charge[0] = 1e-18;
  EXPECT_EQ(moving.measure(p, 2, d, frame1, comm).charge_change, std::numeric_limits<double>::infinity());
}

// With charging on, the error counts against the larger of the field and the field the
// charging law weighs against the work functions: grains charged far below the floor's charge
// have their displacement and charge change counted in units of the floor; above it, not at all.
TEST(FieldRefresh, CountsSmallChargesAgainstTheChargingLawsField) {
  const double field_floor = 1.2e6;  // V/m: 0.6 V over 500 nm
  const RefreshLimits limits = refresh_limits(1e-4, kRadius, field_floor);
  const double floor = field_floor * 4 * kRadius * kRadius / kCoulomb;
  EXPECT_NEAR(limits.charge_floor, floor, 1e-12 * floor);
  EXPECT_EQ(refresh_limits(1e-4, kRadius).charge_floor, 0.0);
  Domain d;
  d.lo = {-1, -1, -1};
  d.hi = {1, 1, 1};
  const Comm &comm = Comm::world();
  for (const double q : {1e-12, 4 * floor}) {
    Particles p;
    p.add(0, 0, 0, {0, 0, 0}, {}, kRadius, 1000, q);
    p.add(1, 0, 0, {1e-2, 0, 0}, {}, kRadius, 1000, -q);
    FieldRefresh refresh(std::nullopt, limits, true, false, 2);
    refresh.mark(p, {});
    p.x[0].x += 2e-4;
    p.charge[1] += 1e-3 * q;
    const RefreshMeasure m = refresh.measure(p, 2, d, {}, comm);
    const double scale = std::max(q, floor);  // (the rms of +-q is q)
    EXPECT_NEAR(m.displacement, 2e-4 * q / scale, 1e-9 * 2e-4 * q / scale) << q;
    // (the sums are in fixed point, units of about 2^-30 of the largest charge: a change of 1e-3 of
    // it is known to about 1e-6 of itself)
    EXPECT_NEAR(m.charge_change, 1e-3 * q / std::sqrt(2.0) / scale, 1e-5 * 1e-3 * q / scale) << q;
  }
}

// A run resumed from a checkpoint refreshes at the same steps, so it continues bit for bit:
// the reference state is in the checkpoint.
TEST(FieldRefresh, AResumedRunRefreshesAtTheSameSteps) {
  const Scenario sc = parse_scenario(vibrated_bed(true, ""), "bed");
  Simulation run(sc);
  for (int s = 0; s < 100; ++s) run.step();
  ByteWriter w;
  run.save(w);
  ByteReader r(w.bytes().data(), w.bytes().size(), "checkpoint in memory");
  Simulation resumed(sc, r);
  const std::int64_t before = run.field_refreshes();
  for (int s = 0; s < 150; ++s) {
    run.step();
    resumed.step();
  }
  EXPECT_EQ(run.field_refreshes() - before, resumed.field_refreshes());
  EXPECT_GT(resumed.field_refreshes(), 0);
  const Particles &a = run.particles(), &b = resumed.particles();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.efield.data(), b.efield.data(), a.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.charge.data(), b.charge.data(), a.size() * sizeof(double)), 0);
}
