// Plane walls: the box container's faces and free planes. A wall is a point
// (at rest) and an inward normal; walls that belong to the container move
// with it. A sphere touches a wall when its centre is closer than its radius.
#pragma once
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "walls/motion.hpp"

namespace tribo {

struct Wall {
  std::string name;  // "z-", "x+", or the scenario's name
  Vec3 point;        // a point of the plane at rest (m)
  Vec3 normal;       // unit, towards the particles
  int material = 0;
  bool moves = false;  // with the container
  bool container_face = false;
  WallElectrical electrical = WallElectrical::Grounded;
  bool electrode = false;  // held at a potential (a conductor)
  bool imaged = false;     // the field solver includes the images of charges in this wall
};

// Where a wall is and moves at this step.
struct WallState {
  Vec3 point, velocity;
};

// What a wall answers about a point x near it (every kind of wall: the contact
// kernels ask nothing else of its shape).
struct WallPoint {
  double distance;  // of x from the wall (m), negative behind it
  Vec3 normal;      // unit, from the wall towards x
  Vec3 velocity;    // of the wall at the point nearest x (m/s)
};

// A plane as it stands at this step: the box's faces and the free planes.
struct PlaneAtStep {
  Vec3 point, normal, velocity;
  PlaneAtStep(const Wall &w, const WallState &s) : point(s.point), normal(w.normal), velocity(s.velocity) {}
  double distance(const Vec3 &x) const { return dot(x - point, normal); }
  WallPoint at(const Vec3 &x) const { return {distance(x), normal, velocity}; }
};

// The container's faces (less the periodic ones and an open top), then the free walls.
std::vector<Wall> make_walls(const Scenario &sc);

}  // namespace tribo
