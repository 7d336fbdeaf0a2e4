#include "field/refresh_criterion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "core/constants.hpp"

namespace tribo {

RefreshLimits refresh_limits(double accuracy, double min_radius, double field_floor) {
  RefreshLimits l;
  l.length = 2 * min_radius;
  l.charge_floor = field_floor * l.length * l.length / kCoulomb;
  const double share = 0.5 * kStaleBudget * accuracy;
  l.displacement = share / kStaleDisplacementError * l.length;
  l.charge_change = share / kStaleChargeError;
  return l;
}

FieldRefresh::FieldRefresh(std::optional<int> interval, RefreshLimits limits, bool charges_change,
                           bool static_conductor, std::int64_t particles)
    : interval_(interval),
      limits_(limits),
      charges_change_(charges_change),
      static_conductor_(static_conductor),
      particles_(std::max<std::int64_t>(particles, 1)) {}

bool FieldRefresh::due(std::int64_t step, const Particles &p, std::size_t owned, const Domain &domain, Vec3 frame,
                       const Comm &comm) const {
  if (interval_) return step % *interval_ == 0;
  const RefreshMeasure m = measure(p, owned, domain, frame, comm);
  return m.displacement > limits_.displacement || m.charge_change > limits_.charge_change;
}

RefreshMeasure FieldRefresh::measure(const Particles &p, std::size_t owned, const Domain &domain, Vec3 frame,
                                     const Comm &comm) const {
  const Vec3 shift = frame - frame_;
  double moved2 = 0, largest = 0;
  for (std::size_t i = 0; i < owned; ++i) {
    moved2 = std::max(moved2, norm2(domain.minimum_image(p.x[i] - shift - p.x_field[i])));
    largest = std::max({largest, std::abs(p.charge[i]), std::abs(p.charge_field[i])});
  }
  std::vector<double> most{std::sqrt(moved2), largest};
  comm.max(most);
  RefreshMeasure m;
  if (most[1] == 0) return m;  // no charge then or now: the field is zero
  m.displacement = most[0] + (static_conductor_ ? norm(shift) : 0.0);
  if (!charges_change_) return m;
  // the sums of squares in integers: each charge (and change) in units of a power of two that
  // puts twice the largest under 2^30 / sqrt(count), so that every sum stays under 2^60 and is
  // exact in any order, on any rank count
  int exponent = 0;
  std::frexp(2 * most[1] * std::sqrt(static_cast<double>(particles_)), &exponent);
  const double unit = std::ldexp(1.0, 30 - exponent);  // a power of two: the products are exact
  std::vector<std::int64_t> sums{0, 0};
  for (std::size_t i = 0; i < owned; ++i) {
    const std::int64_t change = std::llrint((p.charge[i] - p.charge_field[i]) * unit);
    const std::int64_t then = std::llrint(p.charge_field[i] * unit);
    sums[0] += change * change;
    sums[1] += then * then;
  }
  comm.sum(sums);
  const double count = static_cast<double>(particles_);
  const double rms_then = std::sqrt(static_cast<double>(sums[1]) / count) / unit;
  const double rms_change = std::sqrt(static_cast<double>(sums[0]) / count) / unit;
  const double scale = std::max(rms_then, limits_.charge_floor);
  if (scale > 0) {
    m.charge_change = rms_change / scale;
    m.displacement *= rms_then / scale;
  } else if (sums[0] > 0) {
    m.charge_change = std::numeric_limits<double>::infinity();
  }
  return m;
}

void FieldRefresh::mark(Particles &p, Vec3 frame) {
  frame_ = frame;
  std::copy(p.x.begin(), p.x.end(), p.x_field.begin());
  std::copy(p.charge.begin(), p.charge.end(), p.charge_field.begin());
}

std::string FieldRefresh::describe() const {
  if (interval_) return fmt::format("field refresh  every {} steps (field.update_interval)\n", *interval_);
  return fmt::format("field refresh  when a particle has moved {:.3g} m ({:.2g} of 2 R_min) in the container's frame{}"
                     "{}{} since the last (from field.accuracy; field.update_interval fixes the steps)\n",
                     limits_.displacement, limits_.displacement / limits_.length,
                     static_conductor_ ? " plus the container's motion" : "",
                     charges_change_ ? fmt::format(", or the charges changed by {:.2g} of their rms", limits_.charge_change)
                                     : std::string(),
                     limits_.charge_floor > 0
                         ? fmt::format(" (the rms counted as at least {:.3g} C, whose field at 2 R_min, {:.3g} V/m, is "
                                       "the largest work-function difference over charging.cutoff_distance; the "
                                       "displacement scaled by rms / {:.3g} C below it)",
                                       limits_.charge_floor, kCoulomb * limits_.charge_floor / (limits_.length * limits_.length),
                                       limits_.charge_floor)
                         : std::string());
}

}  // namespace tribo
