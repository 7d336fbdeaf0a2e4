#include "flow/outlets.hpp"

namespace tribo {

Departure Outlets::departure(const Particles &p, std::size_t i, int outlet, double t) const {
  Departure d;
  d.time = t;
  d.id = p.id[i];
  d.label = p.label[i];
  d.species = p.species[i];
  d.outlet = outlet;
  d.radius = p.radius[i];
  d.mass = p.mass[i];
  d.charge = p.charge[i];
  d.charge_to_ground = p.charge_sent_to_ground[i];
  d.x = p.x[i];
  d.v = p.v[i];
  if (outlet >= 0) {
    const OutletSpec &o = outlets_[static_cast<std::size_t>(outlet)];
    // back along the velocity to the plane, within the step that crossed it
    const double vn = d.v[o.axis];
    if (!o.box && vn != 0) {
      const double back = (d.x[o.axis] - o.at) / vn;  // s, >= 0 for a grain moving across
      if (back >= 0) {
        d.time = t - back;
        d.x = d.x - back * d.v;
        d.x[o.axis] = o.at;
      }
    }
    d.bin = bin_of(outlet, d.x);
  }
  return d;
}

int Outlets::bin_of(int outlet, const Vec3 &x) const {
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    const BinSpec &bin = bins_[b];
    if (bin.outlet == outlet && x[bin.axis] >= bin.from && x[bin.axis] < bin.to) return static_cast<int>(b);
  }
  return Departure::kNoBin;
}

}  // namespace tribo
