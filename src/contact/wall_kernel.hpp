// The physics of one particle's wall contacts, with no scheduling in it: the
// contact law against each wall it touches (the wall answers distance, normal and
// velocity at the particle: walls/wall.hpp), the charge exchanged with it, and the
// contacts that ended. A particle with no wall contact at the last step reads
// nothing of the contacts' store unless it touches a wall now.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "contact/collision_counts.hpp"
#include "contact/pair_kernel.hpp"
#include "contact/wall_contacts.hpp"
#include "walls/wall.hpp"

namespace tribo {

template <typename Law, bool Charging>
class WallKernel {
 public:
  WallKernel(const ContactStep &s, const std::vector<Wall> &walls, const std::vector<PlaneAtStep> &planes,
             WallContacts &contacts)
      : s_(s), walls_(walls.data()), planes_(planes.data()), nw_(walls.size()), contacts_(contacts) {}

  // Particle ii's walls: forces, torques and charge added to f, t and dq, wall by wall in order.
  TRIBO_KERNEL void particle(std::int64_t ii, Vec3 &f, Vec3 &t, double &dq, CollisionCounts &counts, ContactTally &tally) {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Particles &p = *s_.p;
    const Vec3 xi = p.x[i];
    const double ri = p.radius[i];
    // copied out: the stores below could otherwise change them, as far as the compiler knows
    const PlaneAtStep *planes = planes_;
    const std::size_t nw = nw_;
    bool any = contacts_.count(i) != 0;  // a contact at the last step, or since
    if (!any) {
      // Most grains touch no wall, and none in a dilute flow: one branch-free pass with the
      // state in registers tells, before the loop below (whose slow paths make the compiler
      // keep its values in memory) runs at all. Its test is the loop's, a NaN included.
      bool near = false;
      for (std::size_t w = 0; w < nw; ++w) near |= !(planes[w].distance(xi) >= ri);
      if (!near) return;
    }
    for (std::size_t w = 0; w < nw; ++w) {
      const double dist = planes[w].distance(xi);
      const int wall = static_cast<int>(w);
      if (dist >= ri) {  // off it: a contact that was there has ended
        if (!any) continue;
        WallContact *was = contacts_.find(i, wall);
        if (!was) continue;
        if (was->h.area != 0) end_contact(ii, w, *was, dq, counts);
        contacts_.remove(i, was);
        any = contacts_.count(i) != 0;
        continue;
      }
      // the lowest particle behind a wall (ranges taken over come after the thread's own)
      if (dist < 0 && (tally.behind < 0 || ii < tally.behind) && walls_[w].container_face) {
        tally.behind = ii;
        tally.behind_wall = wall;
      }
      WallContact *now = any ? contacts_.find(i, wall) : nullptr;
      touch(ii, w, WallPoint{dist, planes[w].normal, planes[w].velocity}, now ? *now : contacts_.add(i, wall), f, t, dq,
            counts);
      any = true;
      tally.keep_worst((ri - dist) / ri, ii);
    }
  }

 private:
  TRIBO_KERNEL void touch(std::int64_t ii, std::size_t w, const WallPoint &c, WallContact &slot, Vec3 &f, Vec3 &t, double &dq,
             CollisionCounts &counts) const {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Particles &p = *s_.p;
    const double ri = p.radius[i], dist = c.distance, delta = ri - dist;
    const Vec3 &nrm = c.normal;
    ContactHistory &h = slot.h;
    ContactGeometry g;
    g.delta = delta;
    g.n = nrm;
    g.v_rel = p.v[i] - c.velocity - dist * cross(p.w[i], nrm);
    g.w_rel = p.w[i];
    g.r_star = ri;
    g.m_star = p.mass[i];
    const PairMaterial &pm = (*s_.table)(p.material[i], walls_[w].material);
    const ContactForce cf = Law::force(pm, g, h, s_.dt);
    f += cf.force;
    t += -dist * cross(nrm, cf.tangential) + cf.rolling;
    slot.force = cf.force;
    const double area = pm.area_factor * wall_contact_area(s_.law.area, ri, delta, dist);
    if (h.area == 0) ++counts.started[static_cast<std::size_t>(counts.wall_type(p.species[i], static_cast<int>(w)))];
    if constexpr (Charging) {
      const WallElectrical kind = walls_[w].electrical;
      const double grow = s_.law.effective_growth(area, h.area, h.area_peak);
      if (grow != 0 && kind != WallElectrical::Inert) {
        const double e_n = s_.fields.wall_normal(i, nrm, dist, kind == WallElectrical::Grounded, walls_[w].imaged);
        const double dqw = s_.law.exchanged(grow, p.work_function[i], wall_work_function(w), e_n);
        dq += dqw;
        contacts_.charge(i, w) -= dqw;
      }
    }
    h.area = area;
    h.area_peak = std::max(h.area_peak, area);
  }

  // Counted, history cleared, and under the reversible rule the area's charge given back (at the
  // contact point where it ended, a radius from the centre).
  TRIBO_KERNEL void end_contact(std::int64_t ii, std::size_t w, const WallContact &slot, double &dq, CollisionCounts &counts) const {
    const std::size_t i = static_cast<std::size_t>(ii);
    const Particles &p = *s_.p;
    const ContactHistory &h = slot.h;
    const int type = counts.wall_type(p.species[i], static_cast<int>(w));
    ++counts.ended[static_cast<std::size_t>(type)];
    counts.peak_area_sum[static_cast<std::size_t>(type)] += area_units(h.area_peak);
    if constexpr (Charging) {
      const WallElectrical kind = walls_[w].electrical;
      if (s_.law.rule == TransferRule::Reversible && kind != WallElectrical::Inert) {
        const double e_n = s_.fields.wall_normal(i, planes_[w].normal, p.radius[i], kind == WallElectrical::Grounded,
                                                 walls_[w].imaged);
        const double dqw = s_.law.exchanged(-h.area, p.work_function[i], wall_work_function(w), e_n);
        dq += dqw;
        contacts_.charge(i, w) -= dqw;
      }
    }
  }

  double wall_work_function(std::size_t w) const {
    return s_.table->work_function[static_cast<std::size_t>(walls_[w].material)];
  }

  const ContactStep &s_;
  const Wall *walls_;
  const PlaneAtStep *planes_;
  std::size_t nw_;
  WallContacts &contacts_;
};

}  // namespace tribo
