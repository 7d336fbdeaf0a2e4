// The end of a step for a run of particles whose contact forces are final, done by
// the contact pass's thread while the run is in its cache (a ForceSink): the body
// forces (gravity along -z, q E on each charge, the air's drag), the runaway test of each charge,
// then in a step the second half kick, and when the next step follows at once its
// first half kick and drift and the neighbour list's rebuild test. The same
// arithmetic as the separate loops, so the same bits.
#pragma once
#include <atomic>
#include <cstdint>
#include <limits>
#include <vector>

#include "neighbor/neighbor_list.hpp"
#include "particles/force_sink.hpp"
#include "particles/particles.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

struct StepEndSetup {
  double gravity = 0;  // m/s^2, along -z
  double dt = 0;
  bool kick = false;        // the second half kick (else the forces alone: settling's first pass)
  bool drift_next = false;  // with kick: the next step's first half kick, drift and rebuild test too
  bool check_charges = false;
  // settling's quench: with the kick, a force -m v / quench and a torque -I w / quench on
  // each grain (0: none)
  double quench = 0;
  // the field on the charges: the external one (uniform, or at each centre), and the others' (Particles::efield)
  Vec3 external_uniform;
  const std::vector<Vec3> *external_at = nullptr;
  bool particle_field = false;
  const AirSpec *air = nullptr;  // the air's drag (and buoyancy) on each grain; nullptr: none
};

class StepEnd final : public ForceSink {
 public:
  StepEnd(Particles &p, const NeighborList &list, const StepEndSetup &setup);
  void finished(std::int64_t b, std::int64_t e, Vec3 *f, Vec3 *t, bool stored) override;

  // a particle moved far enough for a new list (in the next step's drift)
  bool moved_far() const { return moved_far_.load(std::memory_order_relaxed); }
  // the lowest particle whose charge ran away, if any
  static constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::int64_t first_runaway() const { return runaway_.load(std::memory_order_relaxed); }

 private:
  void body_forces(std::int64_t b, std::int64_t e, Vec3 *f) const;
  void air_forces(std::int64_t b, std::int64_t e, Vec3 *f) const;
  void quench(std::int64_t b, std::int64_t e, Vec3 *f, Vec3 *t) const;
  void check_charges(std::int64_t b, std::int64_t e);

  Particles &p_;
  const NeighborList &list_;
  StepEndSetup setup_;
  bool field_on_charges_;  // no field anywhere: q E is zero, and the charges need not be read
  std::atomic<bool> moved_far_{false};
  std::atomic<std::int64_t> runaway_{kNone};
};

}  // namespace tribo
