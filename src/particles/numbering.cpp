#include "particles/numbering.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace tribo {

void number_by_slices(Particles &p, const ContainerSpec &c) {
  const std::size_t n = p.size();
  if (n == 0) return;
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const double pitch = 2.0 * rmax * 1.05;  // as the placement's lattice
  const int slow = c.size[0] >= c.size[1] ? 0 : 1, fast = 1 - slow;
  auto bin = [&](double at, double from) { return static_cast<std::int64_t>(std::floor((at - from) / pitch)); };
  struct Key {
    std::int64_t slice, layer;
    double along, z, across;
    std::int64_t label;
    std::size_t at;
    auto tie() const { return std::tie(slice, layer, along, z, across, label); }
  };
  std::vector<Key> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &x = p.x[i];
    keys[i] = {bin(x[slow], c.origin[slow]), bin(x.z, c.origin.z), x[fast], x.z, x[slow], p.label[i], i};
  }
  std::sort(keys.begin(), keys.end(), [](const Key &a, const Key &b) { return a.tie() < b.tie(); });
  p.for_each_field([&](auto &a) {
    auto copy = a;
    for (std::size_t k = 0; k < n; ++k) a[k] = copy[keys[k].at];
  });
  for (std::size_t k = 0; k < n; ++k) p.id[k] = static_cast<std::int64_t>(k);
}

}  // namespace tribo
