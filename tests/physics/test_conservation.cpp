// docs/model.md section 9, check 2: momentum is conserved where no wall acts, and
// elastic frictionless collisions conserve energy.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "helpers.hpp"

using namespace tribo;

namespace {

// A cluster of spheres on a loose lattice, moving towards each other, far from all walls.
Particles cluster(const Scenario &sc, double r, int per_side, double speed, std::uint64_t seed) {
  Rng rng(seed);
  Particles p;
  const double pitch = 2.02 * r;
  int id = 0;
  for (int a = 0; a < per_side; ++a)
    for (int b = 0; b < per_side; ++b)
      for (int c = 0; c < per_side; ++c) {
        const Vec3 x{(a - per_side / 2) * pitch, (b - per_side / 2) * pitch, (c - per_side / 2) * pitch};
        const Vec3 v{rng.uniform(-speed, speed), rng.uniform(-speed, speed), rng.uniform(-speed, speed)};
        p.add(id++, 0, 0, x, v - 0.5 * x * (speed / (per_side * pitch)), r * rng.uniform(0.95, 1.0), sc.materials[0].density, 0);
        p.w.back() = {rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(-100, 100)};
      }
  return p;
}

Vec3 momentum(const Particles &p) {
  Vec3 s;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.mass[i] * p.v[i];
  return s;
}

Vec3 angular_momentum(const Particles &p) {
  Vec3 s;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.mass[i] * cross(p.x[i], p.v[i]) + p.inertia(i) * p.w[i];
  return s;
}

}  // namespace

TEST(Conservation, MomentumWithFrictionAndDamping) {
  const Scenario sc = parse_scenario(test::base_scenario(2.4e9, 0.35, 1200, 1.5e-3, "[contact]\nrestitution = 0.5\nrolling_friction = 0.1\n"),
                                     "t", {"simulation.dt=1e-7"});
  Simulation sim(sc, cluster(sc, 1.5e-3, 5, 0.5, 3));
  const Vec3 p0 = momentum(sim.particles()), l0 = angular_momentum(sim.particles());
  double scale = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) scale += sim.particles().mass[i] * norm(sim.particles().v[i]);
  std::int64_t contacts = 0;
  for (int s = 0; s < 8000; ++s) {
    sim.step();
    contacts = std::max(contacts, sim.observe().contacts_particle);
  }
  EXPECT_GT(contacts, 10);  // the test means something only if the spheres collide
  EXPECT_EQ(sim.observe().contacts_wall, 0);
  const Vec3 p1 = momentum(sim.particles());
  EXPECT_LT(norm(p1 - p0), 1e-12 * scale);
  // angular momentum too (torques are equal and opposite about the contact point)
  const Vec3 l1 = angular_momentum(sim.particles());
  EXPECT_LT(norm(l1 - l0), 1e-6 * norm(l0));
}

TEST(Conservation, EnergyOfElasticFrictionlessCollisions) {
  const Scenario sc = parse_scenario(test::base_scenario(2.4e9, 0.35, 1200, 1.5e-3, "[contact]\nrestitution = 1.0\nfriction = 0.0\n"),
                                     "t", {"simulation.dt=1e-7"});
  Simulation sim(sc, cluster(sc, 1.5e-3, 4, 0.5, 5));
  auto energy = [&] { const auto o = sim.observe(); return o.ke_translational + o.ke_rotational; };
  const double e0 = energy();
  std::int64_t contacts = 0;
  for (int s = 0; s < 8000; ++s) {
    sim.step();
    contacts = std::max(contacts, sim.observe().contacts_particle);
  }
  // end between collisions: check no pair is in contact, so no energy is stored in springs
  for (int s = 0; s < 2000 && sim.observe().contacts_particle > 0; ++s) sim.step();
  ASSERT_EQ(sim.observe().contacts_particle, 0);
  EXPECT_GT(contacts, 5);
  EXPECT_NEAR(energy() / e0, 1.0, 1e-4);
}
