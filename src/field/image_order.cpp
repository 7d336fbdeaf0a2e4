#include "field/image_order.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "charging/contact_field.hpp"
#include "core/rng.hpp"

namespace tribo {

namespace {

// the reference: orders 16 and 32 extrapolated, some ten times closer than the best choice
constexpr ImageSeries kReference{kMaxChosenImageOrder, true};

// On the probe's charges: their own field, and the field of their images by order.
struct ProbeFields {
  std::vector<Vec3> own;
  std::vector<std::vector<Vec3>> by_order;  // [k - 1][i]: images of order k at point i
};

ProbeFields probe_fields(const std::vector<Vec3> &x, const std::vector<ConductingPlane> &planes) {
  std::vector<double> q(x.size());
  Rng rng(0x1a6e5);
  for (double &c : q) c = rng.uniform() < 0.5 ? -1e-12 : 1e-12;
  ProbeFields f;
  f.own.assign(x.size(), Vec3{});
  f.by_order.assign(static_cast<std::size_t>(kReference.highest()), std::vector<Vec3>(x.size()));
  for (std::size_t j = 0; j < x.size(); ++j) {
    for (std::size_t i = 0; i < x.size(); ++i)
      if (i != j) f.own[i] += coulomb_field(q[j], x[i] - x[j]);
    for (const Image &im : images_of(x[j], planes, kReference.highest())) {
      auto &at = f.by_order[static_cast<std::size_t>(im.order - 1)];
      for (std::size_t i = 0; i < x.size(); ++i) at[i] += coulomb_field(q[j] * im.sign, x[i] - im.x);
    }
  }
  return f;
}

std::vector<Vec3> sum_of(const ProbeFields &f, const ImageSeries &s) {
  std::vector<Vec3> e = f.own;
  for (int k = 1; k <= s.highest(); ++k)
    for (std::size_t i = 0; i < e.size(); ++i) e[i] += s.weight(k) * f.by_order[static_cast<std::size_t>(k - 1)][i];
  return e;
}

double error_of(const ProbeFields &f, const std::vector<Vec3> &ref, const ImageSeries &s) {
  const std::vector<Vec3> e = sum_of(f, s);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    num += norm2(e[i] - ref[i]);
    den += norm2(ref[i]);
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

}  // namespace

std::vector<Vec3> box_probe(const Vec3 &origin, const Vec3 &size) {
  std::vector<Vec3> x;
  for (int c = 0; c < kProbeSide; ++c)
    for (int b = 0; b < kProbeSide; ++b)
      for (int a = 0; a < kProbeSide; ++a) {
        const Vec3 f{(a + 0.5) / kProbeSide, (b + 0.5) / kProbeSide, (c + 0.5) / kProbeSide};
        x.push_back(origin + Vec3{f.x * size.x, f.y * size.y, f.z * size.z});
      }
  return x;
}

double image_series_error(const std::vector<Vec3> &probe, const std::vector<ConductingPlane> &planes,
                          const ImageSeries &series) {
  if (planes.empty()) return 0.0;
  const ProbeFields f = probe_fields(probe, planes);
  return error_of(f, sum_of(f, kReference), series);
}

ImageOrderChoice choose_image_order(const std::vector<Vec3> &probe, const std::vector<ConductingPlane> &planes,
                                    double accuracy, int asked) {
  ImageOrderChoice c;
  const Vec3 x0 = probe.empty() ? Vec3{} : probe.front();
  if (planes.empty()) {
    c.series.order = std::max(asked, 1);
    return c;
  }
  const ProbeFields f = probe_fields(probe, planes);
  const std::vector<Vec3> ref = sum_of(f, kReference);
  const auto take = [&](const ImageSeries &s) {
    c.series = s;
    const int top = kReference.highest();
    // past the reference's reach, a plain series' error falls on as 1/order^2
    c.error = s.highest() <= top ? error_of(f, ref, s)
                                 : error_of(f, ref, ImageSeries{top, false}) * std::pow(static_cast<double>(top) / s.order, 2);
    c.images = images_of(x0, planes, s.highest()).size();
  };
  if (asked >= 0) {
    take(ImageSeries{asked, false});
  } else {
    // by cost (the highest order taken), the plain and the extrapolated series of that reach
    std::optional<ImageOrderChoice> best;
    for (int n = 1; n <= kMaxChosenImageOrder && !(best && best->error <= accuracy); ++n)
      for (const ImageSeries &s : {ImageSeries{n, false}, ImageSeries{n / 2, true}}) {
        if (s.order < 1) continue;
        take(s);
        if (!best || c.error < best->error) best = c;
      }
    c = *best;
  }
  c.reached = c.error <= accuracy;
  return c;
}

}  // namespace tribo
