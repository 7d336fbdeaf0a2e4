// What a contact law sees of one contact, and what it keeps between steps.
#pragma once
#include <cmath>

#include "core/vec3.hpp"

namespace tribo {

struct ContactGeometry {
  double delta;   // overlap R_i + R_j - |X_i - X_j| (m), > 0
  Vec3 n;         // unit normal from j to i (from the wall to the particle)
  Vec3 v_rel;     // velocity of i's contact point relative to j's (m/s)
  Vec3 w_rel;     // w_i - w_j (rad/s), for rolling resistance
  double r_star;  // effective radius (m)
  double m_star;  // effective mass (kg)
};

// Per-contact history, kept from step to step while the contact lasts.
struct ContactHistory {
  Vec3 xi;                // tangential spring elongation (m)
  double area = 0;        // contact area at the previous step (m^2); 0: not in contact
  double area_peak = 0;   // largest area of this contact so far (m^2)

  // What a contact can hold (checked when a checkpoint is read).
  bool plausible() const {
    return std::isfinite(xi.x) && std::isfinite(xi.y) && std::isfinite(xi.z) && std::fabs(xi.x) < 1 &&
           std::fabs(xi.y) < 1 && std::fabs(xi.z) < 1 && area >= 0 && area < 1 && area_peak >= area && area_peak < 1;
  }
};

struct ContactForce {
  Vec3 force;         // on i (N); j gets -force
  Vec3 tangential;    // the tangential part of force (N), for the torques
  Vec3 rolling;       // rolling-resistance torque on i (N m); j gets -rolling
  double normal = 0;  // |F_n| (N)
};

}  // namespace tribo
