// Rigid motion of the container as a pure function of time (never integrated,
// so it cannot drift): p(t) = sum_k A_k e_k sin(2 pi f_k t + phi_k).
#pragma once
#include <cmath>
#include <numbers>
#include <vector>

#include "scenario/scenario.hpp"

namespace tribo {

class ContainerMotion {
 public:
  ContainerMotion() = default;
  explicit ContainerMotion(std::vector<VibrationTerm> terms) : terms_(std::move(terms)) {}

  Vec3 offset(double t) const {
    Vec3 p;
    for (const auto &k : terms_) p += k.amplitude * std::sin(2 * std::numbers::pi * k.frequency * t + k.phase) * k.direction;
    return p;
  }
  Vec3 velocity(double t) const {
    Vec3 v;
    for (const auto &k : terms_) {
      const double w = 2 * std::numbers::pi * k.frequency;
      v += k.amplitude * w * std::cos(w * t + k.phase) * k.direction;
    }
    return v;
  }
  // Upper bounds of the speed and acceleration (sum of the terms' peaks).
  double peak_speed() const {
    double s = 0;
    for (const auto &k : terms_) s += k.amplitude * 2 * std::numbers::pi * k.frequency;
    return s;
  }
  double peak_acceleration() const {
    double a = 0;
    for (const auto &k : terms_) a += k.amplitude * std::pow(2 * std::numbers::pi * k.frequency, 2);
    return a;
  }
  // Dimensionless acceleration Gamma = A (2 pi f)^2 / g.
  double gamma(double g) const { return g > 0 ? peak_acceleration() / g : 0.0; }
  bool moves() const { return !terms_.empty(); }

 private:
  std::vector<VibrationTerm> terms_;
};

}  // namespace tribo
