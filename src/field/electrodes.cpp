#include "field/electrodes.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace tribo {

double potential_at(const PotentialSpec &p, double t) {
  switch (p.waveform) {
    case PotentialSpec::Waveform::Constant: return p.offset;
    case PotentialSpec::Waveform::Sine:
      return p.offset + p.amplitude * std::sin(2 * std::numbers::pi * p.frequency * t + p.phase);
    case PotentialSpec::Waveform::Ramp: return p.offset + p.rate * t;
  }
  return 0.0;
}

ExternalField::ExternalField(const Scenario &sc) : uniform_(sc.uniform_field) {
  const auto &c = sc.container;
  const char *axes = "xyz";
  // A face conducts when it is an electrode or a grounded wall of the box.
  auto electrode_on = [&](int axis, int side) -> const ElectrodeSpec * {
    for (const auto &e : sc.electrodes)
      if (e.axis == axis && e.side == side) return &e;
    return nullptr;
  };
  auto face_kind = [&](int axis, int side) {
    if (axis < 2 && c.periodic[axis]) return WallElectrical::Inert;  // no face
    if (axis == 2 && side == 1 && c.open_top) return WallElectrical::Inert;
    return axis < 2 ? c.side_electrical : c.electrical;
  };
  for (std::size_t k = 0; k < sc.electrodes.size(); ++k) {
    const auto &e = sc.electrodes[k];
    const std::string key = fmt::format("field.electrode[{}].face", k);
    const int other = 1 - e.side;
    const ElectrodeSpec *opposite = electrode_on(e.axis, other);
    const bool opposite_grounded = face_kind(e.axis, other) == WallElectrical::Grounded;
    if (!opposite && !opposite_grounded)
      throw Error(fmt::format("electrode on face {}{} needs a conducting face opposite (an electrode or a grounded "
                              "wall) for a field to be solved here",
                              axes[e.axis], e.side ? '+' : '-'),
                  sc.place_of(key), key);
    for (int a = 0; a < 3; ++a) {
      if (a == e.axis) continue;
      for (int s = 0; s < 2; ++s)
        if (face_kind(a, s) == WallElectrical::Grounded || electrode_on(a, s))
          throw Error(fmt::format("electrode on face {}{}: the side faces must be insulating, inert or periodic "
                                  "(container.side_electrical) for the parallel-plate field; other layouts need "
                                  "the mesh field solver, which is not in this version",
                                  axes[e.axis], e.side ? '+' : '-'),
                      sc.place_of(key), key);
    }
    if (e.side == 1 && opposite) continue;  // the pair is entered once, from its low face
    Plate plate;
    plate.axis = e.axis;
    plate.gap = c.size[e.axis];
    PotentialSpec ground;
    if (e.side == 0) {
      plate.low = e.potential;
      plate.high = opposite ? opposite->potential : ground;
    } else {
      plate.low = ground;
      plate.high = e.potential;
    }
    constant_ = constant_ && plate.low.waveform == PotentialSpec::Waveform::Constant &&
                plate.high.waveform == PotentialSpec::Waveform::Constant;
    plates_.push_back(plate);
  }
}

Vec3 ExternalField::at(const Vec3 &, double t) const {
  Vec3 e = uniform_;
  for (const auto &p : plates_) e[p.axis] += (potential_at(p.low, t) - potential_at(p.high, t)) / p.gap;
  return e;
}

}  // namespace tribo
