// When the granules' field is refreshed. With field.update_interval set, every so many
// steps, as always. Unset, when the field kept since the last whole refresh may be off by
// more than its share of field.accuracy, like a neighbour list's skin test:
//  - a particle moved more than `displacement` since then, measured in the container's
//    frame (the conducting faces move with it), with the container's own motion added
//    when a conducting face stands still;
//  - the charges changed, in rms, by more than `charge_change` of their rms then.
// With charging on, the error counts against the larger of the granules' field and the
// field that the charging law weighs against the work functions: the largest difference
// of work functions over charging.cutoff_distance. So the charges' rms counts as at least
// `charge_floor`, the charge whose field at 2 R_min is that field, and the displacement as
// its fraction rms / charge_floor when below (grains of a few pC charge with a field far
// below the contact's, which a stale position changes by nothing that matters).
// The field's error from a stale position grows as the displacement over the nearest
// distance between a charge and a point where the field is taken (2 R_min); from stale
// charges as the change over the charges. The coefficients are in refresh_criterion.cpp.
// Every quantity is reduced exactly (a maximum, sums of integers), so the choice is the
// same on any thread or rank count.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "core/domain.hpp"
#include "core/vec3.hpp"
#include "parallel/comm.hpp"
#include "particles/particles.hpp"

namespace tribo {

// The error model, calibrated on a charged vibrated bed (tests/physics/test_field_refresh.cpp):
// a stale field's relative rms error is at most kStaleDisplacementError times the largest
// displacement over 2 R_min, and kStaleChargeError times the charges' rms change over their rms.
inline constexpr double kStaleDisplacementError = 1.0;
inline constexpr double kStaleChargeError = 1.25;
// The stale field may add this many times field.accuracy to the solver's own error, half from
// the motion and half from the charges.
inline constexpr double kStaleBudget = 10.0;

struct RefreshLimits {
  double length = 0;         // m: the nearest a charge comes to a point where the field is taken
  double displacement = 0;   // m: refresh once a particle moved this far
  double charge_change = 0;  // refresh once the rms of q - q_then passes this fraction of the rms of q_then
  double charge_floor = 0;   // C: the rms of q_then counts as at least this (0: none)
};

// The limits that keep the stale field's rms error within `accuracy` of the larger of its
// rms and `field_floor` (V/m; 0: of its rms), for particles no smaller than `min_radius`.
RefreshLimits refresh_limits(double accuracy, double min_radius, double field_floor = 0);

// What the test measured against the limits.
struct RefreshMeasure {
  double displacement = 0;  // m, the largest since the last refresh (the frame's motion included), times
                            // the rms of q_then over the floor when that is larger
  double charge_change = 0; // rms of q - q_then over the rms of q_then or the floor (infinite when both
                            // are 0 and q changed)
};

class FieldRefresh {
 public:
  FieldRefresh() = default;
  // interval: field.update_interval when set (fixed steps); `charges_change`: charging or
  // relaxation is on; `static_conductor`: a conducting face stays put while the container moves.
  // `particles`: how many in all (the scale of the charge sums).
  FieldRefresh(std::optional<int> interval, RefreshLimits limits, bool charges_change, bool static_conductor,
               std::int64_t particles);

  bool fixed() const { return interval_.has_value(); }
  int interval() const { return interval_.value_or(0); }
  const RefreshLimits &limits() const { return limits_; }

  // Whether a whole refresh is due at this step. Fixed: every interval steps. Else collective:
  // the owned particles [0, owned) against the state marked at the last refresh, `frame`
  // the container's offset now.
  bool due(std::int64_t step, const Particles &p, std::size_t owned, const Domain &domain, Vec3 frame,
           const Comm &comm) const;
  RefreshMeasure measure(const Particles &p, std::size_t owned, const Domain &domain, Vec3 frame,
                         const Comm &comm) const;
  // After a whole refresh: its positions, charges and frame become the reference.
  void mark(Particles &p, Vec3 frame);
  // The container's offset at the last refresh (saved in checkpoints).
  Vec3 frame() const { return frame_; }
  void set_frame(Vec3 frame) { frame_ = frame; }

  // One line for the set-up report: the criterion chosen.
  std::string describe() const;

 private:
  std::optional<int> interval_;
  RefreshLimits limits_;
  bool charges_change_ = false;
  bool static_conductor_ = false;
  std::int64_t particles_ = 1;
  Vec3 frame_;
};

}  // namespace tribo
