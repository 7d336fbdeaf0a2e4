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
#include <mutex>
#include <vector>

namespace tribo {

class RangeSteal {
 public:
  struct Block {
    std::int64_t b0, b1;        // the block's particles
    std::int64_t begin, end;    // its range as it stood when the block was claimed
  };

  // Before each pass: no ranges yet (room for many, so that no claim reallocates).
  void reset(int threads) {
    ranges_.clear();
    ranges_.reserve(static_cast<std::size_t>(threads) * kPerThread);
    owners_ = 0;
  }

  // The owner's own range [begin, end); returns its index.
  int add(std::int64_t begin, std::int64_t end) {
    const std::lock_guard<std::mutex> lock(m_);
    ranges_.push_back({begin, end, begin, begin});
    ++owners_;
    return static_cast<int>(ranges_.size()) - 1;
  }

  // The next block of range r: up to the next multiple of `width`, or the range's end.
  // `highest(b0, b1, end)`: the highest partner below `end` of rows [b0, b1), or b0 (those past the
  // range's end are not summed there: a partner across a periodic boundary need not hold the range).
  // False when the range is done.
  template <typename Highest>
  bool claim(int r, std::int64_t width, Highest &&highest, Block &out) {
    const std::lock_guard<std::mutex> lock(m_);
    Range &g = ranges_[static_cast<std::size_t>(r)];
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
    const std::lock_guard<std::mutex> lock(m_);
    if (owners_ < threads) return -2;
    if (ranges_.size() == ranges_.capacity()) return -1;
    std::int64_t best_left = 0;
    std::size_t best = ranges_.size();
    for (std::size_t r = 0; r < ranges_.size(); ++r) {
      const Range &g = ranges_[r];
      const std::int64_t left = g.end - g.reserved, reach = g.reserved - g.next;
      if ((lowest || left >= std::max(width, reach)) && left > best_left) {
        best_left = left;
        best = r;
      }
    }
    if (best == ranges_.size()) return -1;
    const std::int64_t from = ranges_[best].reserved + (lowest ? 0 : best_left / 2), end = ranges_[best].end;
    const std::int64_t cut = (from + width - 1) / width * width;
    if (cut >= end) return -1;
    ranges_[best].end = cut;
    ranges_.push_back({cut, end, cut, cut});
    ++steals_;
    return static_cast<int>(ranges_.size()) - 1;
  }

  std::int64_t steals() const { return steals_; }  // ranges taken over, over all passes

 private:
  struct Range {
    std::int64_t begin, end;  // end: lowered when another thread takes the rest
    std::int64_t next;        // the first particle not yet claimed
    std::int64_t reserved;    // past every partner of the rows claimed
  };
  static constexpr std::size_t kPerThread = 64;
  std::mutex m_;
  std::vector<Range> ranges_;
  int owners_ = 0;
  std::int64_t steals_ = 0;
};

}  // namespace tribo
