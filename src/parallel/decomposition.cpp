#include "parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tribo {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

Region whole(const Domain &domain) {
  Region r;
  for (int k = 0; k < 3; ++k) {
    r.lo[k] = domain.periodic[k] ? domain.lo[k] : -kInf;
    r.hi[k] = domain.periodic[k] ? domain.hi[k] : kInf;
  }
  return r;
}
}  // namespace

Decomposition::Decomposition() : nodes_(1), regions_(1) {
  for (int k = 0; k < 3; ++k) {
    regions_[0].lo[k] = -kInf;
    regions_[0].hi[k] = kInf;
  }
}

void Decomposition::balance(const Comm &comm, const std::vector<Vec3> &x, const Domain &domain) {
  const int ranks = comm.size();
  struct Group {
    int node, r0, r1;
    Region region;
  };
  nodes_.assign(1, Node{});
  regions_.assign(static_cast<std::size_t>(ranks), whole(domain));
  for (int k = 0; k < 3; ++k) cut_[k] = false;
  std::vector<Group> open{{0, 0, ranks, whole(domain)}};
  std::vector<int> group_of(x.size(), 0);
  // one level of the tree per pass: every rank takes part in every group's cut
  while (!open.empty()) {
    std::vector<Group> split;
    std::vector<int> index(open.size(), -1);
    for (std::size_t g = 0; g < open.size(); ++g) {
      if (open[g].r1 - open[g].r0 == 1) {
        nodes_[static_cast<std::size_t>(open[g].node)].rank = open[g].r0;
        regions_[static_cast<std::size_t>(open[g].r0)] = open[g].region;
      } else {
        index[g] = static_cast<int>(split.size());
        split.push_back(open[g]);
      }
    }
    if (split.empty()) break;
    // particles of groups that became leaves are settled: -1 from here on
    for (int &g : group_of)
      if (g >= 0) g = index[static_cast<std::size_t>(g)];
    const std::size_t groups = split.size();
    // each group's particles: how many, and their bounding box
    std::vector<std::int64_t> total(groups, 0);
    std::vector<double> lo(3 * groups, kInf), hi(3 * groups, -kInf);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (group_of[i] < 0) continue;
      const auto g = static_cast<std::size_t>(group_of[i]);
      ++total[g];
      for (int k = 0; k < 3; ++k) {
        lo[3 * g + k] = std::min(lo[3 * g + k], x[i][k]);
        hi[3 * g + k] = std::max(hi[3 * g + k], x[i][k]);
      }
    }
    comm.sum(total);
    comm.min(lo);
    comm.max(hi);
    // across the longest extent, between the extreme particles
    std::vector<int> axis(groups, 0);
    std::vector<double> a(groups), b(groups);
    std::vector<std::int64_t> target(groups);
    for (std::size_t g = 0; g < groups; ++g) {
      const Region &r = split[g].region;
      double longest = -1;
      for (int k = 0; k < 3; ++k) {
        const double l = total[g] > 0 ? hi[3 * g + k] - lo[3 * g + k] : (std::isfinite(r.hi[k] - r.lo[k]) ? r.hi[k] - r.lo[k] : 0.0);
        if (l > longest) { longest = l; axis[g] = k; }
      }
      const int k = axis[g];
      if (total[g] > 0) {
        a[g] = lo[3 * g + k];
        b[g] = std::nextafter(hi[3 * g + k], kInf);
      } else {
        a[g] = b[g] = std::isfinite(r.hi[k] - r.lo[k]) ? 0.5 * (r.lo[k] + r.hi[k]) : 0.0;
      }
      const int n = split[g].r1 - split[g].r0, low = n / 2;
      target[g] = (total[g] * low) / n;
      if (target[g] == 0) b[g] = a[g];
    }
    // bisection on the count below the cut: below(a) < target <= below(b)
    std::vector<std::int64_t> below(groups);
    for (int iter = 0; iter < 64; ++iter) {
      std::fill(below.begin(), below.end(), 0);
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (group_of[i] < 0) continue;
        const auto g = static_cast<std::size_t>(group_of[i]);
        below[g] += x[i][axis[g]] < 0.5 * (a[g] + b[g]);
      }
      comm.sum(below);
      for (std::size_t g = 0; g < groups; ++g) {
        const double c = 0.5 * (a[g] + b[g]);
        if (!(c > a[g] && c < b[g])) continue;  // converged to adjacent doubles
        (below[g] >= target[g] ? b[g] : a[g]) = c;
      }
    }
    std::vector<Group> next;
    std::vector<int> child(2 * groups);
    for (std::size_t g = 0; g < groups; ++g) {
      const Group &G = split[g];
      const int k = axis[g];
      Node &node = nodes_[static_cast<std::size_t>(G.node)];
      node.axis = k;
      node.at = b[g];
      if (domain.periodic[k]) cut_[k] = true;
      const int mid = G.r0 + (G.r1 - G.r0) / 2;
      Region low = G.region, high = G.region;
      low.hi[k] = b[g];
      high.lo[k] = b[g];
      node.low = static_cast<int>(nodes_.size());
      node.high = node.low + 1;
      const int low_node = node.low, high_node = node.high;  // (push_back may move `node`)
      nodes_.push_back(Node{});
      nodes_.push_back(Node{});
      child[2 * g] = static_cast<int>(next.size());
      next.push_back({low_node, G.r0, mid, low});
      child[2 * g + 1] = static_cast<int>(next.size());
      next.push_back({high_node, mid, G.r1, high});
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (group_of[i] < 0) continue;
      const auto g = static_cast<std::size_t>(group_of[i]);
      group_of[i] = child[2 * g + (x[i][axis[g]] < b[g] ? 0 : 1)];
    }
    open = std::move(next);
  }
  std::vector<std::int64_t> count(static_cast<std::size_t>(ranks), 0);
  for (const Vec3 &xi : x) ++count[static_cast<std::size_t>(owner(xi))];
  comm.sum(count);
  std::int64_t most = 0, all = 0;
  for (auto c : count) { most = std::max(most, c); all += c; }
  imbalance_ = all > 0 ? static_cast<double>(most) * ranks / static_cast<double>(all) : 1.0;
}

int Decomposition::owner(const Vec3 &x) const {
  std::size_t n = 0;
  while (nodes_[n].axis >= 0) n = static_cast<std::size_t>(x[nodes_[n].axis] < nodes_[n].at ? nodes_[n].low : nodes_[n].high);
  return nodes_[n].rank;
}

double Decomposition::distance(const Vec3 &x, int r, const Domain &domain) const {
  const Region &g = region(r);
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    double d = std::max({g.lo[k] - x[k], x[k] - g.hi[k], 0.0});
    if (domain.periodic[k]) {
      const double L = domain.length(k);
      for (double s : {-L, L}) d = std::min(d, std::max({g.lo[k] - (x[k] + s), (x[k] + s) - g.hi[k], 0.0}));
    }
    d2 += d * d;
  }
  return std::sqrt(d2);
}

}  // namespace tribo
