// Direct Coulomb summation: the reference every other solver is tested against.
#include <cmath>

#include "charging/charging_law.hpp"
#include "charging/contact_field.hpp"
#include "core/parallel.hpp"
#include "field/field_solver.hpp"

namespace tribo {

std::vector<Image> images_of(const Vec3 &x, const std::vector<ConductingPlane> &planes, int order) {
  struct Node {
    Image im;
    int last_plane;
  };
  std::vector<Image> out;
  std::vector<Node> frontier{{{x, 1.0}, -1}};
  for (int o = 0; o < order; ++o) {
    std::vector<Node> next;
    for (const auto &node : frontier)
      for (std::size_t k = 0; k < planes.size(); ++k) {
        if (static_cast<int>(k) == node.last_plane) continue;  // reflecting back gives the parent
        const auto &pl = planes[k];
        const Vec3 y = node.im.x - 2 * dot(node.im.x - pl.point, pl.normal) * pl.normal;
        bool seen = norm2(y - x) < 1e-24;
        for (const auto &o2 : out) seen = seen || norm2(o2.x - y) < 1e-24;
        for (const auto &n2 : next) seen = seen || norm2(n2.im.x - y) < 1e-24;
        if (seen) continue;
        next.push_back({{y, -node.im.sign}, static_cast<int>(k)});
        out.push_back({y, -node.im.sign});
      }
    frontier = std::move(next);
  }
  return out;
}

namespace {

class DirectSolver final : public FieldSolver {
 public:
  explicit DirectSolver(int image_order) : order_(image_order) {}

  double compute_part(const Particles &p, const std::vector<std::size_t> &mine, const std::vector<std::size_t> &targets,
                      const std::vector<ConductingPlane> &planes, std::vector<Vec3> &e) override {
    const std::int64_t n = static_cast<std::int64_t>(targets.size());
    e.assign(p.size(), Vec3{});
    grad_.assign(p.size(), Sym3{});
    // the image set is the same reflection pattern for every charge: store it per particle
    images_.resize(p.size());
    for (std::size_t j = 0; j < p.size(); ++j) images_[j] = images_of(p.x[j], planes, planes.empty() ? 0 : order_);
    phi_.assign(p.size(), 0.0);
    for_each_index(n, [&](std::int64_t ii) {
      const std::size_t i = targets[static_cast<std::size_t>(ii)];
      Vec3 field;
      Sym3 grad;
      double phi = 0;
      for (std::size_t j = 0; j < p.size(); ++j) {
        const double qj = p.charge[j];
        if (qj == 0) continue;
        if (j != i) {
          const Vec3 d = p.x[i] - p.x[j];
          const double r2 = norm2(d), r = std::sqrt(r2);
          field += (kCoulomb * qj / (r2 * r)) * d;
          grad += coulomb_gradient(qj, d);
          phi += kCoulomb * qj / r;
        }
        for (const auto &im : images_[j]) {
          const Vec3 d = p.x[i] - im.x;
          const double r2 = norm2(d), r = std::sqrt(r2);
          field += (kCoulomb * qj * im.sign / (r2 * r)) * d;
          grad += coulomb_gradient(qj * im.sign, d);
          phi += kCoulomb * qj * im.sign / r;
        }
      }
      e[i] = field;
      grad_[i] = grad;
      phi_[i] = phi;
    });
    double energy = 0;  // (mine are among the targets: this rank's own particles)
    for (std::size_t i : mine) energy += 0.5 * p.charge[i] * phi_[i];
    return energy;
  }

  const std::vector<Sym3> *gradient() const override { return &grad_; }

 private:
  int order_;
  std::vector<Sym3> grad_;
  std::vector<std::vector<Image>> images_;
  std::vector<double> phi_;
};

}  // namespace

std::unique_ptr<FieldSolver> make_direct_solver(int image_order) { return std::make_unique<DirectSolver>(image_order); }

}  // namespace tribo
