// Direct Coulomb summation: the reference every other solver is tested against.
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "charging/charging_law.hpp"
#include "charging/contact_field.hpp"
#include "core/parallel.hpp"
#include "field/field_solver.hpp"
#include "field/image_order.hpp"

namespace tribo {

std::vector<Image> images_of(const Vec3 &x, const std::vector<ConductingPlane> &planes, int order) {
  struct Node {
    Image im;
    int last_plane;
  };
  // an image reached by two paths is one image: positions are compared to a nanometre
  // (the paths' round-off is some 1e-19 m), hashed so that high orders stay linear in their count
  const auto key = [](const Vec3 &y) {
    const auto c = [](double v) { return static_cast<std::uint64_t>(std::llround(v * 1e9)); };
    return (c(y.x) * 0x9e3779b97f4a7c15ULL) ^ (c(y.y) * 0xc2b2ae3d27d4eb4fULL) ^ (c(y.z) * 0x165667b19e3779f9ULL);
  };
  std::unordered_multimap<std::uint64_t, Vec3> seen;
  const auto visited = [&](const Vec3 &y) {
    const auto [b, e] = seen.equal_range(key(y));
    for (auto it = b; it != e; ++it)
      if (norm2(it->second - y) < 1e-24) return true;
    return false;
  };
  seen.emplace(key(x), x);
  std::vector<Image> out;
  std::vector<Node> frontier{{{x, 1.0, 0}, -1}};
  for (int o = 0; o < order; ++o) {
    std::vector<Node> next;
    for (const auto &node : frontier)
      for (std::size_t k = 0; k < planes.size(); ++k) {
        if (static_cast<int>(k) == node.last_plane) continue;  // reflecting back gives the parent
        const auto &pl = planes[k];
        const Vec3 y = node.im.x - 2 * dot(node.im.x - pl.point, pl.normal) * pl.normal;
        if (visited(y)) continue;
        seen.emplace(key(y), y);
        const Image im{y, -node.im.sign, o + 1};
        next.push_back({im, static_cast<int>(k)});
        out.push_back(im);
      }
    frontier = std::move(next);
  }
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
    // the image set is the same reflection pattern for every charge: store it per particle
    images_.resize(p.size());
    for (std::size_t j = 0; j < p.size(); ++j) {
      images_[j] = images_of(p.x[j], planes, planes.empty() ? 0 : series_.highest());
      for (Image &im : images_[j]) im.sign *= series_.weight(im.order);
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
