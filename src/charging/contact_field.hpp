// The field of the other charges at a contact point (docs/model.md section 4, "The field at a
// contact"): every charge but the two touching bodies', and every image, taken
// from the field solver's values at the grains' centres. The touching grains'
// own charges are added by the callers, exactly, at the contact point.
//
// Between two centres the field of the others is interpolated along the line
// of centres: with the field's gradient at both ends, by a cubic Hermite
// interpolant (error of order (R/d)^4 of a charge's field at distance d);
// without it, linearly (error about 3 (R/d)^2, the mean of the two centres for
// equal radii). At a wall, by a step from the one centre along the normal.
#pragma once
#include "charging/charging_law.hpp"
#include "core/vec3.hpp"

namespace tribo {

// The field k q d / |d|^3 of a point charge q at offset d (the point less the charge).
inline Vec3 coulomb_field(double q, const Vec3 &d) {
  const double r2 = norm2(d);
  return (kCoulomb * q / (r2 * std::sqrt(r2))) * d;
}

// Its gradient, k q (I - 3 d d / |d|^2) / |d|^3.
inline Sym3 coulomb_gradient(double q, const Vec3 &d) {
  const double r2 = norm2(d), a = kCoulomb * q / (r2 * std::sqrt(r2)), b = -3 * a / r2;
  return {a + b * d.x * d.x, a + b * d.y * d.y, a + b * d.z * d.z, b * d.x * d.y, b * d.x * d.z, b * d.y * d.z};
}

// What the solver gives at one centre: the field of every charge but the
// grain's own (its images included), and the gradient of that field when the
// solver computes it (else null).
struct CentreField {
  Vec3 e;
  const Sym3 *g = nullptr;
};

// The field of the others at the contact of grains i and j, charges qi and qj,
// d = x_i - x_j, the contact point `li` from i's centre along -d. The partner's
// own field is taken out of each centre's value first.
inline Vec3 pair_contact_field(const CentreField &at_i, double qi, const CentreField &at_j, double qj, const Vec3 &d,
                               double li) {
  const double r = std::sqrt(norm2(d)), s = li / r;
  const Vec3 ei = at_i.e - coulomb_field(qj, d), ej = at_j.e - coulomb_field(qi, -1.0 * d);
  if (!at_i.g || !at_j.g) return (1 - s) * ei + s * ej;
  const Vec3 u = (-1.0 / r) * d;  // from i to j
  // the slopes along the segment, per unit of s
  const Vec3 di = r * ((*at_i.g - coulomb_gradient(qj, d)) * u), dj = r * ((*at_j.g - coulomb_gradient(qi, -1.0 * d)) * u);
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * ei + (s3 - 2 * s2 + s) * di + (3 * s2 - 2 * s3) * ej + (s3 - s2) * dj;
}

// The normal component (along the wall's normal n, into the box) of the field of
// the others at the contact point of a grain `dist` from a plane wall, less the
// grain's own image in that wall when `imaged` (the callers count it exactly).
// With the gradient: a step from the centre to the wall. At a conducting wall
// the others and their images are mirror images of each other, so the normal
// field is even in the distance from the wall, E_n(z) = a + b z^2: half the
// first-order step gives a, to order dist^4. Elsewhere the whole step, to order
// dist^2.
inline double wall_contact_field_n(const CentreField &at_i, double qi, const Vec3 &n, double dist, bool imaged) {
  // the image -qi at 2 dist behind the centre: field -k qi / (4 dist^2) n at the centre
  const double image_n = imaged ? -kCoulomb * qi / (4 * dist * dist) : 0.0;
  double e_n = dot(at_i.e, n) - image_n;
  if (at_i.g) {
    // n.G.n of that image: k qi / (4 dist^3)
    const double image_nn = imaged ? kCoulomb * qi / (4 * dist * dist * dist) : 0.0;
    e_n -= (imaged ? 0.5 : 1.0) * dist * (dot(n, *at_i.g * n) - image_nn);
  }
  return e_n;
}

// The field the charging law sees along a contact's normal, from this step's parts: the external
// field (electrodes and uniform field: one vector, or at each centre where it varies in space), the
// touching bodies' own charges at the contact point, and the others' field (the solver's at the
// centres, taken to the contact point above). The one place the pair and wall paths get it from.
struct ContactFieldSources {
  Vec3 e_uniform;                    // V/m, where the external field is the same everywhere
  const Vec3 *e_local = nullptr;     // or at each centre
  const Vec3 *efield = nullptr;      // the others' field at each centre (null: not used)
  const Sym3 *gradient = nullptr;    // its gradient, where the solver gives it
  const double *charge = nullptr;    // C, per particle

  CentreField centre(std::size_t k) const { return CentreField{efield[k], gradient ? gradient + k : nullptr}; }
  // the external field at a pair's contact: the mean of the two centres' where it varies
  Vec3 external_at_pair(std::size_t i, std::size_t j) const {
    return e_local ? 0.5 * (e_local[i] + e_local[j]) : e_uniform;
  }
  Vec3 external_at(std::size_t i) const { return e_local ? e_local[i] : e_uniform; }
  // the others' field at the contact of i and j, d = x_i - x_j, the contact `li` from i's centre
  Vec3 others_at_pair(std::size_t i, std::size_t j, const Vec3 &d, double li) const {
    return pair_contact_field(centre(i), charge[i], centre(j), charge[j], d, li);
  }
  // Along the normal n (from j to i) at the contact of i and j, `li` and `lj` from the centres:
  // the sum in the order the batch kernel takes it (contact/pair_batch.cpp), for the same bits.
  double pair_normal(std::size_t i, std::size_t j, const Vec3 &d, const Vec3 &n, double li, double lj) const {
    double e_n = dot(external_at_pair(i, j), n) + kCoulomb * (charge[j] / (lj * lj) - charge[i] / (li * li));
    if (efield) e_n += dot(others_at_pair(i, j, d, li), n);
    return e_n;
  }
  // Along a wall's normal n (into the box) at the contact of grain i, `dist` from the wall: its own
  // charge at the contact point, doubled by its image in a grounded wall, and the others' there
  // (`imaged`: the solver counts the grain's image in this wall, which its own term holds already).
  double wall_normal(std::size_t i, const Vec3 &n, double dist, bool grounded, bool imaged) const {
    const double own = kCoulomb * charge[i] / (dist * dist) * (grounded ? 2.0 : 1.0);
    double e_n = dot(external_at(i), n) - own;
    if (efield) e_n += wall_contact_field_n(centre(i), charge[i], n, dist, imaged);
    return e_n;
  }
};

}  // namespace tribo
