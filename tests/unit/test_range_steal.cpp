// The pair pass's ranges: what a thread that is done may take over from a slower one.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "schedule/range_steal.hpp"

using namespace tribo;

namespace {
constexpr std::int64_t kWidth = 256;
}

// Blocks end on multiples of the width; the range's end stops them.
TEST(RangeSteal, TheOwnerClaimsItsBlocksInOrderUpToItsEnd) {
  RangeSteal s;
  s.reset(1);
  const int r = s.add(100, 700);
  RangeSteal::Block b{};
  std::vector<std::pair<std::int64_t, std::int64_t>> seen;
  while (s.claim(r, kWidth, [](std::int64_t b0, std::int64_t, std::int64_t) { return b0; }, b)) {
    seen.emplace_back(b.b0, b.b1);
    EXPECT_EQ(b.begin, 100);
    EXPECT_EQ(b.end, 700);
  }
  const std::vector<std::pair<std::int64_t, std::int64_t>> expected{{100, 256}, {256, 512}, {512, 700}};
  EXPECT_EQ(seen, expected);
}

// Nothing is taken below a partner of a row already claimed: the owner sums into those.
TEST(RangeSteal, NothingIsTakenThatAClaimedRowReaches) {
  for (const int reach : {3000, 600}) {
    RangeSteal s;
    s.reset(2);
    const int r = s.add(0, 4096);
    s.add(4096, 4096);  // the other thread's, done
    RangeSteal::Block b{};
    ASSERT_TRUE(s.claim(r, kWidth, [&](std::int64_t, std::int64_t, std::int64_t) { return reach; }, b));
    const int taken = s.steal(2, kWidth);
    if (reach == 3000) {
      // 1095 left past the reserve, fewer than the 2745 of its rows' reach: not worth it
      EXPECT_EQ(taken, -1);
      continue;
    }
    // 3495 left past 601: half of it, up to a multiple of the width
    ASSERT_GE(taken, 0);
    ASSERT_TRUE(s.claim(taken, kWidth, [](std::int64_t b0, std::int64_t, std::int64_t) { return b0; }, b));
    EXPECT_EQ(b.b0, 2560);
    EXPECT_EQ(b.begin, 2560);
    EXPECT_EQ(b.end, 4096);
    EXPECT_GT(b.b0, reach);
    // the owner's blocks now stop where the taken range starts, and see the lower end
    std::int64_t last = 0;
    while (s.claim(r, kWidth, [](std::int64_t b0, std::int64_t, std::int64_t) { return b0; }, b)) {
      EXPECT_EQ(b.end, 2560);
      last = b.b1;
    }
    EXPECT_EQ(last, 2560);
    EXPECT_EQ(s.steals(), 1);
  }
}

// A thread that is done before another has added its range is told to ask again.
TEST(RangeSteal, ATakeWaitsUntilEveryThreadHasAddedItsRange) {
  RangeSteal s;
  s.reset(2);
  s.add(0, 1000);
  EXPECT_EQ(s.steal(2, kWidth), -2);
  s.add(1000, 9000);
  EXPECT_GE(s.steal(2, kWidth), 0);
}

// Threads that claim their own ranges and take over each other's, at once, claim every particle
// exactly once, each block within the range it was claimed from. In every other round the last
// thread holds on after its first block until another has taken over part of its range, so that
// take-overs happen however the system runs the threads (on a busy machine one may run to its end
// before another starts).
TEST(RangeSteal, ThreadsTakingOverAtOnceClaimEveryParticleOnce) {
  constexpr std::int64_t n = 20000;
  std::int64_t steals = 0;
  for (const int threads : {2, 3}) {
    for (int round = 0; round < 20; ++round) {
      RangeSteal s;
      s.reset(threads);
      std::vector<std::atomic<int>> claimed(n);
      std::atomic<int> outside{0};
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
          // uneven shares, so that the fast ones take over
          const std::int64_t b = t == 0 ? 0 : n / 8 * t, e = t + 1 == threads ? n : n / 8 * (t + 1);
          int range = s.add(b, e);
          bool hold = round % 2 == 0 && t + 1 == threads;
          RangeSteal::Block blk{};
          // each row reaches 300 particles ahead, as a slice's rows reach the next
          auto reach = [](std::int64_t, std::int64_t b1, std::int64_t end) { return std::min(b1 + 300, end - 1); };
          for (;;) {
            if (s.claim(range, kWidth, reach, blk)) {
              if (blk.b0 < blk.begin || blk.b1 > blk.end) ++outside;
              for (std::int64_t i = blk.b0; i < blk.b1; ++i) claimed[static_cast<std::size_t>(i)].fetch_add(1);
              const auto since = std::chrono::steady_clock::now();
              while (hold && s.steals() == 0 && std::chrono::steady_clock::now() - since < std::chrono::seconds(20))
                std::this_thread::yield();
              hold = false;
              continue;
            }
            while ((range = s.steal(threads, kWidth)) == -2) std::this_thread::yield();
            if (range < 0) break;
          }
        });
      for (auto &th : pool) th.join();
      EXPECT_EQ(outside.load(), 0);
      std::int64_t wrong = 0;
      for (const auto &c : claimed) wrong += c.load() != 1;
      ASSERT_EQ(wrong, 0) << threads << " threads, round " << round;
      steals += s.steals();
    }
  }
  EXPECT_GE(steals, 20);  // (at least one in each round where the last thread holds on)
}
