// Direct Coulomb summation: the reference every other solver is tested against.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "charging/charging_law.hpp"
#include "charging/contact_field.hpp"
#include "core/parallel.hpp"
#include "field/field_solver.hpp"
#include "field/image_order.hpp"

namespace tribo {

namespace {

// An image as a map of the charge's position: y = A x + b, a product of reflections.
struct ImageMap {
  double a[3][3];
  Vec3 b;
  double sign;
  int order;
  Vec3 operator()(const Vec3 &x) const {
    return Vec3{a[0][0] * x.x + a[0][1] * x.y + a[0][2] * x.z, a[1][0] * x.x + a[1][1] * x.y + a[1][2] * x.z,
                a[2][0] * x.x + a[2][1] * x.y + a[2][2] * x.z} +
           b;
  }
};

// The reflection across `pl` after `m`.
ImageMap reflected(const ImageMap &m, const ConductingPlane &pl) {
  const Vec3 &n = pl.normal;
  const double c = 2 * dot(pl.point, n);
  ImageMap r = m;
  for (int j = 0; j < 3; ++j) {
    const double nd = n.x * m.a[0][j] + n.y * m.a[1][j] + n.z * m.a[2][j];
    for (int i = 0; i < 3; ++i) r.a[i][j] = m.a[i][j] - 2 * n[i] * nd;
  }
  r.b = m.b - 2 * dot(m.b, n) * n + c * n;
  r.sign = -m.sign;
  r.order = m.order + 1;
  return r;
}

// The distinct images up to `order` reflections, in the order of a breadth-first walk. Two
// walks that give one map (the reflections of perpendicular planes commute) are told apart by
// where they take a point in general position: each image lies in a cell of its own, and
// the walks' round-off (some 1e-16 m) is far below their distance. Points are compared in
// buckets of a micrometre, each with its neighbours, so that no rounding splits a pair.
std::vector<ImageMap> image_maps(const std::vector<ConductingPlane> &planes, int order) {
  Vec3 g;
  double span = 1e-3;
  for (const auto &pl : planes) g += (1.0 / static_cast<double>(planes.size())) * pl.point;
  for (const auto &pl : planes) span = std::max(span, std::sqrt(norm2(pl.point - g)));
  g += 0.1 * span * Vec3{std::sqrt(2.0) - 1, std::sqrt(3.0) - 1.5, std::sqrt(5.0) - 2};
  const auto cell = [](double v) { return static_cast<std::int64_t>(std::floor(v * 1e6)); };
  const auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL ^
           static_cast<std::uint64_t>(k) * 0x165667b19e3779f9ULL;
  };
  std::unordered_multimap<std::uint64_t, Vec3> seen;
  const auto visited = [&](const Vec3 &y) {
    const std::int64_t c[3] = {cell(y.x), cell(y.y), cell(y.z)};
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          const auto [b, e] = seen.equal_range(key(c[0] + di, c[1] + dj, c[2] + dk));
          for (auto it = b; it != e; ++it)
            if (norm2(it->second - y) < 1e-18) return true;
        }
    return false;
  };
  const auto remember = [&](const Vec3 &y) { seen.emplace(key(cell(y.x), cell(y.y), cell(y.z)), y); };
  struct Node {
    ImageMap m;
    int last_plane;
  };
  ImageMap identity{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {}, 1.0, 0};
  remember(g);
  std::vector<ImageMap> out;
  std::vector<Node> frontier{{identity, -1}};
  for (int o = 0; o < order; ++o) {
    std::vector<Node> next;
    for (const auto &node : frontier)
      for (std::size_t k = 0; k < planes.size(); ++k) {
        if (static_cast<int>(k) == node.last_plane) continue;  // reflecting back gives the parent
        const ImageMap m = reflected(node.m, planes[k]);
        const Vec3 y = m(g);
        if (visited(y)) continue;
        remember(y);
        next.push_back({m, static_cast<int>(k)});
        out.push_back(m);
      }
    frontier = std::move(next);
  }
  return out;
}

}  // namespace

std::vector<Image> images_of(const Vec3 &x, const std::vector<ConductingPlane> &planes, int order) {
  std::vector<Image> out;
  for (const ImageMap &m : image_maps(planes, order)) out.push_back({m(x), m.sign, m.order});
  return out;
}

namespace {

class DirectSolver final : public FieldSolver {
 public:
  explicit DirectSolver(const ImageSeries &series) : series_(series) {}

  double compute_part(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                      const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) override {
    const std::int64_t n = static_cast<std::int64_t>(targets.size());
    e.assign(p.size(), Vec3{});
    if (gradient_) grad_.assign(p.size(), Sym3{});
    // the image set is the same reflection pattern for every charge: found once, stored per particle
    const std::vector<ImageMap> maps = image_maps(planes, planes.empty() ? 0 : series_.highest());
    images_.resize(p.size());
    for (std::size_t j = 0; j < p.size(); ++j) {
      images_[j].clear();
      for (const ImageMap &m : maps) images_[j].push_back({m(p.x[j]), m.sign * series_.weight(m.order), m.order});
    }
    phi_.assign(p.size(), 0.0);
    for_each_index(n, [&](std::int64_t ii) {
      const std::size_t i = targets[static_cast<std::size_t>(ii)];
      if (gradient_) sum_at<true>(p, i, e);
      else sum_at<false>(p, i, e);
    });
    double energy = 0;  // (mine are among the targets: this rank's own particles)
    for (std::size_t i : mine) energy += 0.5 * p.charge[i] * phi_[i];
    return energy;
  }

  const std::vector<Sym3> *gradient() const override { return gradient_ ? &grad_ : nullptr; }
  void want_gradient(bool on) override { gradient_ = on; }

 private:
  // the field (into e), the potential and (with Gradient) the gradient at particle i
  template <bool Gradient>
  void sum_at(const Particles &p, std::size_t i, std::vector<Vec3> &e) {
    Vec3 field;
    Sym3 grad;
    double phi = 0;
    const auto add = [&](double q, const Vec3 &d) {
      const double r2 = norm2(d), r = std::sqrt(r2), a = kCoulomb * q / (r2 * r);
      field += a * d;
      phi += kCoulomb * q / r;
      if constexpr (Gradient) {
        const double b = -3 * a / r2;
        grad += Sym3{a + b * d.x * d.x, a + b * d.y * d.y, a + b * d.z * d.z, b * d.x * d.y, b * d.x * d.z, b * d.y * d.z};
      }
    };
    for (std::size_t j = 0; j < p.size(); ++j) {
      const double qj = p.charge[j];
      if (qj == 0) continue;
      if (j != i) add(qj, p.x[i] - p.x[j]);
      for (const auto &im : images_[j]) add(qj * im.sign, p.x[i] - im.x);
    }
    e[i] = field;
    if constexpr (Gradient) grad_[i] = grad;
    phi_[i] = phi;
  }

  ImageSeries series_;
  bool gradient_ = false;
  std::vector<Sym3> grad_;
  std::vector<std::vector<Image>> images_;
  std::vector<double> phi_;
};

}  // namespace

std::unique_ptr<FieldSolver> make_direct_solver(const ImageSeries &series) { return std::make_unique<DirectSolver>(series); }

}  // namespace tribo
