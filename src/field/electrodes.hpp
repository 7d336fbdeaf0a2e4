// Electrodes: faces of the box held at potentials that may change in time
// (constant, sine, ramp), and the external field they and the uniform field
// make. The field is linear in the potentials: it is solved once per unit
// potential on each electrode face (the other faces grounded, insulating or
// periodic; UnitFaceField) and scaled (docs/model.md section 5).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "field/face_field.hpp"
#include "scenario/scenario.hpp"

namespace tribo {

class ExternalField {
 public:
  ExternalField() = default;
  // Throws Error (naming field.electrode[k].face) for an electrode on a face that is not there.
  explicit ExternalField(const Scenario &sc);

  // The field (V/m) and potential (V) at point x and time t.
  Vec3 at(const Vec3 &x, double t) const;
  double potential(const Vec3 &x, double t) const;
  // The same at every point (it may still change in time).
  bool uniform() const { return uniform_in_space_; }
  bool constant() const { return constant_; }

 private:
  Vec3 uniform_, origin_;
  struct Electrode {
    PotentialSpec potential;
    std::shared_ptr<const UnitFaceField> unit;
  };
  std::vector<Electrode> electrodes_;
  bool constant_ = true, uniform_in_space_ = true;
};

double potential_at(const PotentialSpec &p, double t);

// The electrical condition each face of the container puts on the external field:
// electrodes and grounded walls fix phi, insulating and inert walls and an open
// top let no field through, periodic axes have no faces.
BoxFaces box_faces(const Scenario &sc);

}  // namespace tribo
