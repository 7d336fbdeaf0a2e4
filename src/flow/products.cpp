#include "flow/products.hpp"

#include <algorithm>
#include <cmath>

namespace tribo {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double Product::mass() const {
  double m = 0;
  for (const Tally &t : species) m += t.mass;
  return m;
}

double Product::purity(std::size_t s) const {
  const double total = mass();
  return total > 0 ? species[s].mass / total : kNaN;
}

double Product::recovery(std::size_t s, const std::vector<Tally> &fed) const {
  return fed[s].mass > 0 ? species[s].mass / fed[s].mass : kNaN;
}

std::vector<Product> collect_products(const Scenario &sc, const std::vector<Departure> &departures) {
  const std::size_t ns = sc.species.size(), nb = sc.bins.size(), no = sc.outlets.size();
  std::vector<Product> out(nb + no + 1);
  for (std::size_t b = 0; b < nb; ++b) {
    out[b].outlet = sc.outlets[static_cast<std::size_t>(sc.bins[b].outlet)].name;
    out[b].bin = sc.bins[b].name;
  }
  for (std::size_t o = 0; o < no; ++o) out[nb + o].outlet = sc.outlets[o].name;
  out.back().outlet = "lost";
  for (Product &p : out) p.species.resize(ns);
  for (const Departure &d : departures) {
    const std::size_t row = d.outlet == Departure::kLost ? nb + no
                            : d.bin == Departure::kNoBin ? nb + static_cast<std::size_t>(d.outlet)
                                                         : static_cast<std::size_t>(d.bin);
    out[row].species[static_cast<std::size_t>(d.species)].add(d);
  }
  return out;
}

std::vector<SplitPoint> splitter_curve(const Scenario &sc, const std::vector<Departure> &departures, int outlet,
                                       int points) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  int axis = 0;
  for (const BinSpec &b : sc.bins)
    if (b.outlet == outlet) {
      lo = std::min(lo, b.from);
      hi = std::max(hi, b.to);
      axis = b.axis;
    }
  if (!(lo < hi) || points < 2) return {};
  const std::size_t ns = sc.species.size();
  // the leaving points by position, so that each splitter position is a prefix
  std::vector<const Departure *> left;
  for (const Departure &d : departures)
    if (d.outlet == outlet) left.push_back(&d);
  std::stable_sort(left.begin(), left.end(), [&](const Departure *a, const Departure *b) { return a->x[axis] < b->x[axis]; });
  std::vector<double> total(ns, 0.0);
  for (const Departure *d : left) total[static_cast<std::size_t>(d->species)] += d->mass;
  std::vector<SplitPoint> curve;
  std::vector<double> below(ns, 0.0);
  std::size_t k = 0;
  for (int i = 0; i < points; ++i) {
    SplitPoint p;
    p.at = lo + (hi - lo) * i / (points - 1);
    for (; k < left.size() && left[k]->x[axis] < p.at; ++k) below[static_cast<std::size_t>(left[k]->species)] += left[k]->mass;
    p.below = below;
    p.above.resize(ns);
    for (std::size_t s = 0; s < ns; ++s) p.above[s] = total[s] - below[s];
    curve.push_back(std::move(p));
  }
  return curve;
}

double side_purity(const std::vector<double> &side, std::size_t s) {
  double total = 0;
  for (double m : side) total += m;
  return total > 0 ? side[s] / total : kNaN;
}

double side_recovery(const std::vector<double> &side, std::size_t s, const std::vector<Tally> &fed) {
  return fed[s].mass > 0 ? side[s] / fed[s].mass : kNaN;
}

}  // namespace tribo
