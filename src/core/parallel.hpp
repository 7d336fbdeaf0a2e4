// Below this many items a loop runs on one thread: a parallel region costs
// microseconds, more than the work of a few hundred particles.
#pragma once
#include <cstdint>

namespace tribo {
inline constexpr std::int64_t kParallelMin = 256;
}
