// The threads' ranges of the pair pass, and how a thread that is done with its own takes over the
// far end of another's. On a shared host one thread is late at random (the host stalls it for a
// while): at N = 20000 on two threads the other waited 4-5 % of its time for it. Taking work over
// keeps both busy, and changes no result: where a range ends never does (see contact_forces.hpp).
//
// A range's owner claims its blocks one by one, in order, and with each raises the range's
// `reserved`: past every partner of every row it has claimed. A thread that is done takes the upper
// half of what lies past `reserved` in the range with most left. No pair already handed out reaches
// into that half, so every sum the owner keeps for a particle there is still empty, and the half is
// a range like the others: its particles with a source below it wait for pass 2, as at any range's
// start. A new range costs those waiting particles, so only a large enough rest is taken.
#pragma once
#include <cstdint>

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>

namespace tribo {

class RangeSteal {
 public:
  struct Block {
    std::int64_t b0, b1;        // the block's particles
    std::int64_t begin, end;    // its range as it stood when the block was claimed
  };

  // Before each pass (on one thread): no ranges yet, room for many.
  void reset(int threads) {
    const int room = threads * kPerThread;
    if (room > room_) {
      slots_ = std::make_unique<Range[]>(static_cast<std::size_t>(room));
      room_ = room;
    }
    const int used = std::min(taken_.load(std::memory_order_relaxed), room_);  // (by the last pass)
    for (int r = 0; r < used; ++r) slots_[r].ready.store(false, std::memory_order_relaxed);
    taken_.store(0, std::memory_order_relaxed);
    owners_.store(0, std::memory_order_relaxed);
  }

  // The owner's own range [begin, end); returns its index.
  int add(std::int64_t begin, std::int64_t end) {
    const int r = taken_.fetch_add(1, std::memory_order_relaxed);  // (owners are fewer than the room)
    publish(r, begin, end);
    owners_.fetch_add(1, std::memory_order_release);
    return r;
  }

  // The next block of range r: up to the next multiple of `width`, or the range's end.
  // `highest(b0, b1, end)`: the highest partner below `end` of rows [b0, b1), or b0 (those past the
  // range's end are not summed there: a partner across a periodic boundary need not hold the range).
  // False when the range is done. Each range has its own lock on its own cache lines: an owner's
  // claims touch nothing the other threads write, where one lock for all passed its line between
  // the cores at every claim (a few hundred ns each on a virtual machine, 40 claims a thread a step
  // at N = 20000).
  template <typename Highest>
  bool claim(int r, std::int64_t width, Highest &&highest, Block &out) {
    Range &g = slots_[r];
    const std::lock_guard<std::mutex> lock(g.m);
    if (g.next >= g.end) return false;
    const std::int64_t b0 = g.next, b1 = std::min(g.end, (b0 / width + 1) * width);
    g.next = b1;
    g.reserved = std::max({g.reserved, b1, static_cast<std::int64_t>(highest(b0, b1, g.end)) + 1});
    out = {b0, b1, g.begin, g.end};
    return true;
  }

  // A range taken from the one with most left, cut on a multiple of `width`; -1 when no range has
  // enough left past its reserve (a block, and the reach of its rows: the particles that will wait
  // for pass 2, about a reach of them, stay fewer than those taken); -2 while some thread has not
  // yet added its own range (`threads` of them), to be asked again. (Taking at a rest of one reach
  // left the least waiting at the barrier, both threads' over 3000 steps at N = 20000: 0.27-0.30 s,
  // against 0.28-0.37 s at two reaches, 0.36 s at four and 0.45-0.48 s not taking.)
  // `lowest`: for the tests, the cut as low as it may be (at the reserve), whatever is left.
  int steal(int threads, std::int64_t width, bool lowest = false) {
    if (owners_.load(std::memory_order_acquire) < threads) return -2;
    const int seen = std::min(taken_.load(std::memory_order_acquire), room_);
    // the one with most left, each looked at under its own lock (never two locks at once)
    auto left_of = [&](const Range &g) -> std::int64_t {
      const std::int64_t left = g.end - g.reserved, reach = g.reserved - g.next;
      return lowest || left >= std::max(width, reach) ? left : 0;
    };
    std::int64_t best_left = 0;
    int best = -1;
    for (int r = 0; r < seen; ++r) {
      Range &g = slots_[r];
      if (!g.ready.load(std::memory_order_acquire)) continue;
      const std::lock_guard<std::mutex> lock(g.m);
      const std::int64_t left = left_of(g);
      if (left > best_left) {
        best_left = left;
        best = r;
      }
    }
    if (best < 0) return -1;
    const int mine = taken_.fetch_add(1, std::memory_order_relaxed);
    if (mine >= room_) return -1;
    std::int64_t cut, end;
    {
      Range &g = slots_[best];
      const std::lock_guard<std::mutex> lock(g.m);
      const std::int64_t left = left_of(g);  // (the owner may have claimed more since)
      if (left <= 0) return -1;
      cut = (g.reserved + (lowest ? 0 : left / 2) + width - 1) / width * width;
      end = g.end;
      if (cut >= end) return -1;
      g.end = cut;
    }
    publish(mine, cut, end);
    steals_.fetch_add(1, std::memory_order_relaxed);
    return mine;
  }

  std::int64_t steals() const { return steals_.load(std::memory_order_relaxed); }  // ranges taken over, over all passes

 private:
  struct alignas(64) Range {
    std::mutex m;
    std::int64_t begin = 0, end = 0;  // end: lowered when another thread takes the rest
    std::int64_t next = 0;            // the first particle not yet claimed
    std::int64_t reserved = 0;        // past every partner of the rows claimed
    std::atomic<bool> ready{false};   // set once the fields are this pass's
  };
  void publish(int r, std::int64_t begin, std::int64_t end) {
    Range &g = slots_[r];
    {
      const std::lock_guard<std::mutex> lock(g.m);
      g.begin = begin, g.end = end, g.next = begin, g.reserved = begin;
    }
    g.ready.store(true, std::memory_order_release);
  }
  static constexpr int kPerThread = 64;
  std::unique_ptr<Range[]> slots_;
  int room_ = 0;
  std::atomic<int> taken_{0}, owners_{0};
  std::atomic<std::int64_t> steals_{0};
};

}  // namespace tribo
