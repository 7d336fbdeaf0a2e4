// How many reflections the direct sum takes. Between two opposite conducting
// planes the image series converges only as 1/order^2 (one image per plane is
// off by tens of per cent in a box with grounded sides), so by default the sum
// is extrapolated (Richardson): the images of orders K+1 to 2K count 4/3 times,
// which cancels the 1/K^2 term, and K is chosen from field.accuracy by the
// error each choice gives on a probe of charges, against the series
// extrapolated from orders 16 and 32.
#pragma once
#include <cstddef>
#include <vector>

#include "field/field_solver.hpp"

namespace tribo {

// The images the direct sum takes: every image of order up to `order` (weight 1)
// or, extrapolated, those up to 2 order with weight 4/3 past `order`.
struct ImageSeries {
  int order = 1;
  bool extrapolated = false;
  int highest() const { return extrapolated ? 2 * order : order; }
  double weight(int image_order) const { return extrapolated && image_order > order ? 4.0 / 3.0 : 1.0; }
};

struct ImageOrderChoice {
  ImageSeries series;
  double error = 0;        // estimated relative rms field error
  std::size_t images = 0;  // image charges of one charge
  bool reached = true;     // the error is within the accuracy asked for
};

// The highest order a choice takes (the extrapolated K is at most half of it).
inline constexpr int kMaxChosenImageOrder = 16;

// The probe: a lattice of kProbeSide^3 points in the box, the same however the
// particles lie (so that a resumed run chooses the same series).
inline constexpr int kProbeSide = 4;
std::vector<Vec3> box_probe(const Vec3 &origin, const Vec3 &size);

// The estimated relative rms field error of a series, on charges of seeded random sign at the probe's points.
double image_series_error(const std::vector<Vec3> &probe, const std::vector<ConductingPlane> &planes,
                          const ImageSeries &series);

// The series with the fewest images within `accuracy` (else the most accurate one up to
// kMaxChosenImageOrder), or the plain series of order `asked` when that is given (>= 0).
ImageOrderChoice choose_image_order(const std::vector<Vec3> &probe, const std::vector<ConductingPlane> &planes,
                                    double accuracy, int asked = -1);

}  // namespace tribo
