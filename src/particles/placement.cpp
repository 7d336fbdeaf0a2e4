#include "particles/placement.hpp"

#include "particles/numbering.hpp"
#include "particles/initial_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

namespace tribo {

double draw_radius(const RadiusDistribution &d, Rng &rng) {
  using K = RadiusDistribution::Kind;
  switch (d.kind) {
    case K::Fixed: return d.mean;
    case K::Uniform: return rng.uniform(d.min, d.max);
    case K::Normal:
    case K::LogNormal:
      // Truncated by rejection where the window holds a fair part of the distribution (the
      // radii of every bundled scenario come from it), else by the inverse distribution
      // function, exact in any window that validation lets through (1e-6 of it or more).
      if (d.window_mass() < 0.01) return d.draw_in_window(rng.uniform());
      for (int tries = 0; tries < 100000; ++tries) {
        double r;
        if (d.kind == K::Normal) {
          r = d.mean + d.std * rng.normal();
        } else {
          // a log-normal whose radius has the given mean and standard deviation
          const double s2 = std::log(1 + (d.std * d.std) / (d.mean * d.mean));
          r = std::exp(std::log(d.mean) - 0.5 * s2 + std::sqrt(s2) * rng.normal());
        }
        if (r >= d.min && r <= d.max) return r;
      }
      return d.draw_in_window(rng.uniform());  // a chance under 1e-400
  }
  return d.mean;
}

namespace {

// The most this process may use (bytes), and what sets it: physical memory,
// the address-space limit (ulimit -v) or the cgroup's (a container, a batch job).
std::pair<double, const char *> memory_limit() {
  double limit = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  const char *what = "this machine's memory";
  auto lower = [&](double bytes, const char *name) {
    if (bytes > 0 && (limit <= 0 || bytes < limit)) { limit = bytes; what = name; }
  };
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
    lower(static_cast<double>(as.rlim_cur), "the address-space limit (ulimit -v)");
  // cgroup v2, then v1 (which says "no limit" with a number near 2^63)
  for (const char *file : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(file);
    double bytes = 0;
    if (in >> bytes && bytes < 1e18) lower(bytes, "the cgroup's memory limit");
  }
  return {limit, what};
}

}  // namespace

std::string memory_need(double particles) {
  const auto [limit, what] = memory_limit();
  return fmt::format("{:.3g} particles need about {:.3g} GiB, and {} is {:.3g} GiB", particles,
                     particles * kBytesPerParticle / 1073741824.0, what, limit / 1073741824.0);
}

void check_memory(double particles, const SourcePlace &where) {
  const double bytes = particles * kBytesPerParticle;
  const auto [limit, what] = memory_limit();
  if (limit > 0 && bytes > 0.8 * limit)
    throw Error(fmt::format("{:.3g} particles need about {:.3g} GiB, more than {} of {:.3g} GiB allows", particles,
                            bytes / 1073741824.0, what, limit / 1073741824.0),
                where);
}

double expected_particles(const Scenario &sc) {
  double expected = 0;
  for (const auto &sp : sc.species) {
    const double m = sc.materials[static_cast<std::size_t>(sp.material)].density * 4.0 / 3.0 * std::numbers::pi *
                     std::pow(sp.radius.min, 3);
    expected += sp.count ? static_cast<double>(*sp.count) : sp.mass ? *sp.mass / m : 0.0;  // neither: a CSV's
  }
  return expected;
}

Particles place_particles(const Scenario &sc, Rng &rng) {
  struct Draw {
    int species;
    double radius;
  };
  std::vector<Draw> draws;
  double expected = 0;
  for (std::size_t s = 0; s < sc.species.size(); ++s) {
    const auto &sp = sc.species[s];
    const double m = sc.materials[static_cast<std::size_t>(sp.material)].density * 4.0 / 3.0 * std::numbers::pi *
                     std::pow(sp.radius.min, 3);
    expected += sp.count ? static_cast<double>(*sp.count) : sp.mass ? *sp.mass / m : 0.0;  // neither: fed grains
    check_memory(expected, sc.place_of(fmt::format("species[{}]", s)));
  }
  for (std::size_t s = 0; s < sc.species.size(); ++s) {
    const auto &sp = sc.species[s];
    const double density = sc.materials[static_cast<std::size_t>(sp.material)].density;
    if (sp.count) {
      for (std::int64_t k = 0; k < *sp.count; ++k) draws.push_back({static_cast<int>(s), draw_radius(sp.radius, rng)});
    } else if (sp.mass) {
      double mass = 0;
      while (mass < *sp.mass) {
        const double r = draw_radius(sp.radius, rng);
        draws.push_back({static_cast<int>(s), r});
        mass += density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
      }
    }
  }
  // mix the species: Fisher-Yates with the scenario's generator
  for (std::size_t k = draws.size(); k > 1; --k) std::swap(draws[k - 1], draws[rng.below(k)]);

  if (draws.empty()) return Particles{};  // (the grains may all come from feeders)
  double rmax = 0;
  for (const auto &d : draws) rmax = std::max(rmax, d.radius);
  const auto &c = sc.container;
  const double pitch = 2.0 * rmax * 1.05;
  int nsite[2];
  double step[2], start[2];
  for (int k = 0; k < 2; ++k) {
    if (c.periodic[k]) {
      nsite[k] = std::max(1, static_cast<int>(std::floor(c.size[k] / pitch)));
      step[k] = c.size[k] / nsite[k];
      start[k] = c.origin[k] + 0.5 * step[k];
    } else {
      // a site fewer than fit, so that each layer can shift by up to a pitch (below), unless one
      // is all that fits
      const int fit = std::max(0, static_cast<int>(std::floor((c.size[k] - 2 * 0.025 * rmax) / pitch)));
      nsite[k] = fit > 1 ? fit - 1 : fit;
      step[k] = pitch;
      start[k] = c.origin[k] + 0.025 * rmax + 0.5 * pitch;
    }
  }
  if (!draws.empty() && (nsite[0] == 0 || nsite[1] == 0))
    throw Error(fmt::format("the container is too narrow for particles of radius {:g} m", rmax),
                sc.place_of("container.size"), "container.size");
  const std::size_t per_layer = static_cast<std::size_t>(nsite[0]) * static_cast<std::size_t>(nsite[1]);
  const std::size_t layers = draws.empty() ? 0 : (draws.size() + per_layer - 1) / per_layer;
  const double top = c.origin.z + 0.5 * pitch + static_cast<double>(layers) * pitch;
  if (!c.open_top && top > c.origin.z + c.size.z)
    throw Error(fmt::format("{} particles need {} layers ({:.4g} m) and do not fit under the closed top at {:.4g} m",
                            draws.size(), layers, top - c.origin.z, c.size.z),
                sc.place_of("container.size"), "container.size");

  // draw k's site: along x, along y, and its layer
  auto site_of = [&](std::size_t k) {
    const std::size_t in_layer = k % per_layer, nx = static_cast<std::size_t>(nsite[0]);
    return std::array<std::size_t, 3>{in_layer % nx, in_layer / nx, k / per_layer};
  };
  // Each layer shifted sideways at random: a grain then rests off the top of the one below and
  // the lattice falls into a random packing at once, not after its columns buckle slowly.
  std::vector<std::array<double, 2>> shift(layers);
  for (auto &s : shift)
    for (int k = 0; k < 2; ++k)
      s[static_cast<std::size_t>(k)] = c.periodic[k] ? rng.uniform(0, step[k])
                                                     : rng.uniform(0, c.size[k] - 0.05 * rmax - nsite[k] * pitch);
  Particles p;
  for (std::size_t k = 0; k < draws.size(); ++k) {
    const auto site = site_of(k);
    const double r = draws[k].radius;
    const double room = std::max(0.0, 0.5 * std::min(step[0], pitch) - r) * 0.9;
    const auto &s = shift[site[2]];
    Vec3 pos{start[0] + s[0] + static_cast<double>(site[0]) * step[0], start[1] + s[1] + static_cast<double>(site[1]) * step[1],
             c.origin.z + 0.5 * pitch + static_cast<double>(site[2]) * pitch};
    pos.x += rng.uniform(-room, room);
    pos.y += rng.uniform(-room, room);
    pos.z += rng.uniform(-room, room);
    for (int a = 0; a < 2; ++a)
      if (c.periodic[a] && pos[a] >= c.origin[a] + c.size[a]) pos[a] -= c.size[a];
    const double v0 = sc.initial_speed;
    const Vec3 vel{rng.uniform(-v0, v0), rng.uniform(-v0, v0), rng.uniform(-v0, v0)};
    const auto &sp = sc.species[static_cast<std::size_t>(draws[k].species)];
    const double q = sp.initial_charge + (sp.initial_charge_std > 0 ? sp.initial_charge_std * rng.normal() : 0.0);
    p.add(static_cast<std::int64_t>(k), draws[k].species, sp.material, pos, vel, r,
          sc.materials[static_cast<std::size_t>(sp.material)].density, q);
  }
  // Numbered slice by slice across the longer horizontal axis, as a bed read from a file is: the
  // threads take runs of ids, which then meet over a small vertical plane instead of a whole layer.
  // (Two threads at N = 20000: 0.93 of the time of ids layer by layer, one thread the same.)
  number_by_slices(p, c);
  p.label = p.id;
  check_initial_state(sc, p, {});
  return p;
}

}  // namespace tribo
