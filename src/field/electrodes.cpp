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

BoxFaces box_faces(const Scenario &sc) {
  const auto &c = sc.container;
  BoxFaces box;
  box.origin = c.origin;
  box.size = c.size;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      FaceCondition &f = box.face[axis][side];
      if (axis < 2 && c.periodic[axis]) {
        f = FaceCondition::Periodic;
        continue;
      }
      const WallElectrical e = axis < 2 ? c.side_electrical : c.electrical;
      f = e == WallElectrical::Grounded ? FaceCondition::Grounded : FaceCondition::Insulating;
      for (const auto &el : sc.electrodes)
        if (el.axis == axis && el.side == side) f = FaceCondition::Grounded;  // phi fixed; superposed below
      if (axis == 2 && side == 1 && c.open_top) f = FaceCondition::Insulating;  // no face there
    }
  return box;
}

ExternalField::ExternalField(const Scenario &sc) : uniform_(sc.uniform_field), origin_(sc.container.origin) {
  const auto &c = sc.container;
  const BoxFaces box = box_faces(sc);
  for (std::size_t k = 0; k < sc.electrodes.size(); ++k) {
    const auto &e = sc.electrodes[k];
    const std::string key = fmt::format("field.electrode[{}].face", k);
    const std::string face = fmt::format("{}{}", "xyz"[e.axis], e.side ? '+' : '-');
    if (e.axis < 2 && c.periodic[e.axis])
      throw Error(fmt::format("electrode on face {}: the container is periodic along {}, so there is no face there",
                              face, "xyz"[e.axis]),
                  sc.place_of(key), key);
    if (e.axis == 2 && e.side == 1 && c.open_top)
      throw Error("electrode on face z+: the container's top is open (container.open_top); close it to put an "
                  "electrode there",
                  sc.place_of(key), key);
    Electrode el;
    el.potential = e.potential;
    el.unit = std::make_shared<const UnitFaceField>(box, e.axis, e.side);
    constant_ = constant_ && e.potential.waveform == PotentialSpec::Waveform::Constant;
    uniform_in_space_ = uniform_in_space_ && el.unit->uniform();
    electrodes_.push_back(std::move(el));
  }
}

Vec3 ExternalField::at(const Vec3 &x, double t) const {
  Vec3 e = uniform_;
  for (const auto &el : electrodes_) e += potential_at(el.potential, t) * el.unit->field(x);
  return e;
}

double ExternalField::potential(const Vec3 &x, double t) const {
  double phi = -dot(uniform_, x - origin_);
  for (const auto &el : electrodes_) phi += potential_at(el.potential, t) * el.unit->potential(x);
  return phi;
}

}  // namespace tribo
