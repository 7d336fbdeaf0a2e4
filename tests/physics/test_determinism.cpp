// Results are identical bit for bit for any thread count.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <utility>

#include <omp.h>

#include "scenario/scenario.hpp"
#include "core/error.hpp"
#include "run/simulation.hpp"

using namespace tribo;

namespace {

const char *kBed = R"([simulation]
dt = "1 us"
seed = 9
[[material]]
name = "A"
density = 1140
youngs_modulus = 2.7e9
poisson_ratio = 0.39
[[material]]
name = "B"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.37
[contact]
restitution = 0.7
friction = 0.4
rolling_friction = 0.02
[[contact.pair]]
materials = ["A", "B"]
restitution = 0.6
[container]
size = ["24 mm", "24 mm", "60 mm"]
material = "A"
[[container.vibration]]
amplitude = "0.4 mm"
frequency = "60 Hz"
[[container.vibration]]
direction = [1, 0, 0]
amplitude = "0.2 mm"
frequency = "60 Hz"
phase = "90 deg"
[[species]]
name = "a"
material = "A"
count = 250
radius = { distribution = "uniform", min = "1.2 mm", max = "1.6 mm" }
[[species]]
name = "b"
material = "B"
count = 250
radius = "1.4 mm"
[placement]
initial_speed = "0.1 m/s"
)";

// `fused`: each step but the last promises the next (its drift done in the step before)
// `cut`: the threads' shares of the work pinned (else they follow the threads' pace)
// `taken`: how many ranges a thread that was done took over from a slower one
// `take_over`: on one thread, the tests' take-over every this many blocks (0: none)
std::vector<double> state_after(int threads, int steps, bool fused = false, std::int64_t *builds = nullptr,
                                std::vector<double> cut = {}, const std::string &text = kBed,
                                std::int64_t *taken = nullptr, int take_over = 0) {
  omp_set_num_threads(threads);
  const Scenario sc = parse_scenario(text, "bed");
  Simulation sim(sc);
  sim.contacts().set_schedule_policy(SchedulePolicy{cut, take_over});
  for (int s = 0; s < steps; ++s) sim.step(fused && s + 1 < steps);
  if (builds) *builds = sim.neighbors().builds();
  if (taken) *taken = sim.contacts().ranges_taken_over();
  std::vector<double> out;
  const auto &p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (const Vec3 *v : {&p.x[i], &p.v[i], &p.w[i]}) {
      out.push_back(v->x);
      out.push_back(v->y);
      out.push_back(v->z);
    }
  return out;
}

// 2000 grains thrown at 1 m/s into a wider box
std::string thrown_bed() {
  std::string text = kBed;
  for (const auto &[from, to] : {std::pair<std::string, std::string>{"count = 250", "count = 1000"},
                                 {"size = [\"24 mm\", \"24 mm\", \"60 mm\"]", "size = [\"48 mm\", \"48 mm\", \"60 mm\"]"},
                                 {"initial_speed = \"0.1 m/s\"", "initial_speed = \"1 m/s\""}})
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from)) text.replace(at, from.size(), to);
  return text;
}

}  // namespace

TEST(Determinism, OneAndTwoThreadsAgreeBitForBit) {
  const auto one = state_after(1, 6000);
  const auto two = state_after(2, 6000);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
  omp_set_num_threads(2);
}

// The run changes its thread count between steps when one thread is faster (ThreadChoice),
// also between a step and the one whose drift it did: the bits are those of one thread.
TEST(Determinism, ChangingTheThreadCountBetweenStepsChangesNoBit) {
  const auto one = state_after(1, 2000, true);
  omp_set_num_threads(2);
  Simulation sim(parse_scenario(kBed, "bed"));
  const int pattern[] = {2, 2, 1, 2, 1, 1, 2};
  for (int s = 0; s < 2000; ++s) {
    omp_set_num_threads(pattern[(s / 7) % 7]);
    sim.step(s + 1 < 2000);
  }
  std::vector<double> switched;
  const auto &p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (const Vec3 *v : {&p.x[i], &p.v[i], &p.w[i]}) switched.insert(switched.end(), {v->x, v->y, v->z});
  ASSERT_EQ(one.size(), switched.size());
  EXPECT_EQ(std::memcmp(one.data(), switched.data(), one.size() * sizeof(double)), 0);
  omp_set_num_threads(2);
}

// The threads' ranges follow their measured pace, so where they fall differs from run to run:
// pinned far apart (and on three threads), the bits are those of one thread.
TEST(Determinism, WhereTheThreadsRangesFallChangesNoBit) {
  const auto one = state_after(1, 2000, true);
  for (const std::vector<double> &cut : {std::vector<double>{0, 0.2, 1}, std::vector<double>{0, 0.8, 1},
                                         std::vector<double>{0, 0.1, 0.5, 1}}) {
    const auto many = state_after(static_cast<int>(cut.size()) - 1, 2000, true, nullptr, cut);
    ASSERT_EQ(one.size(), many.size());
    EXPECT_EQ(std::memcmp(one.data(), many.data(), one.size() * sizeof(double)), 0) << cut[1];
  }
  omp_set_num_threads(2);
}

// The pairs between two threads' ranges: their partners wait for pass 2, which adds what each
// pair left them. 2000 grains thrown at 1 m/s, so that many such pairs touch and the waiting
// particles span several of the pass's blocks of 256: the bits of one thread, on two and three
// threads, the ranges pinned or following the threads' pace. Pinned at a tenth of the work, the
// first thread is soon done and takes over the upper part of a slower thread's range, past every
// partner the slower one has summed so far, again and again. (How often depends on the system:
// with other tests on the cores, the threads may take turns on one and none is taken over. The
// next test takes over in a set order, on one thread, and counts.)
TEST(Determinism, PairsBetweenTheThreadsRangesGiveTheBitsOfOneThread) {
  const std::string text = thrown_bed();
  const auto one = state_after(1, 600, true, nullptr, {}, text);
  for (const std::vector<double> &cut :
       {std::vector<double>{}, std::vector<double>{0, 0.3, 1}, std::vector<double>{0, 0.4, 0.7, 1},
        std::vector<double>{0, 0.1, 1}, std::vector<double>{0, 0.1, 0.5, 1}}) {
    const int threads = cut.empty() ? 2 : static_cast<int>(cut.size()) - 1;
    const auto many = state_after(threads, 600, true, nullptr, cut, text);
    ASSERT_EQ(one.size(), many.size());
    EXPECT_EQ(std::memcmp(one.data(), many.data(), one.size() * sizeof(double)), 0)
        << threads << " threads, first cut " << (cut.empty() ? -1.0 : cut[1]);
  }
  omp_set_num_threads(2);
}

// The same in a set order, on one thread: after every block or every few, the rest of the range is
// taken over from the lowest particle another thread could take it, done, and the range resumed.
// A take-over that reached below a partner the range had summed for would give other bits.
TEST(Determinism, ARangeTakenOverFromItsLowestAllowedParticleGivesTheSameBits) {
  const std::string text = thrown_bed();
  const auto plain = state_after(1, 600, true, nullptr, {}, text);
  for (const int every : {1, 3}) {
    std::int64_t taken = 0;
    const auto split = state_after(1, 600, true, nullptr, {}, text, &taken, every);
    EXPECT_GE(taken, 600) << every;  // one a step at least
    ASSERT_EQ(plain.size(), split.size());
    EXPECT_EQ(std::memcmp(plain.data(), split.data(), plain.size() * sizeof(double)), 0) << every;
  }
}

TEST(Determinism, ADriftDoneInTheStepBeforeGivesTheSameBits) {
  std::int64_t builds_plain = 0, builds_fused = 0;
  const auto plain = state_after(1, 3000, false, &builds_plain);
  const auto fused = state_after(1, 3000, true, &builds_fused);
  const auto fused_two = state_after(2, 3000, true);
  EXPECT_GT(builds_plain, 2);  // the rebuild test taken in the fused pass is exercised
  EXPECT_EQ(builds_fused, builds_plain);
  ASSERT_EQ(plain.size(), fused.size());
  EXPECT_EQ(std::memcmp(plain.data(), fused.data(), plain.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(plain.data(), fused_two.data(), plain.size() * sizeof(double)), 0);
  omp_set_num_threads(2);
}

TEST(Determinism, TheStateCannotBeReadBetweenAStepAndTheOneItPromised) {
  Simulation sim(parse_scenario(kBed, "bed"));
  sim.step(true);
  EXPECT_TRUE(sim.ahead());
  EXPECT_THROW(sim.gather(), Error);
  sim.step();
  EXPECT_FALSE(sim.ahead());
  EXPECT_NO_THROW(sim.gather());
}

TEST(Determinism, SameSeedSameBedOtherSeedOtherBed) {
  const Scenario a = parse_scenario(kBed, "bed");
  const Scenario b = parse_scenario(kBed, "bed", {"simulation.seed=10"});
  Simulation sa(a), sa2(a), sb(b);
  EXPECT_EQ(sa.particles().x[17].x, sa2.particles().x[17].x);
  EXPECT_NE(sa.particles().x[17].x, sb.particles().x[17].x);
}
