#include <gtest/gtest.h>

#include <set>

#include "core/rng.hpp"
#include "contact/pair_contacts.hpp"
#include "neighbor/neighbor_list.hpp"

using namespace tribo;

namespace {

// All pairs closer than r_i + r_j + skin, by brute force.
std::set<std::pair<int, int>> brute_force(const Particles &p, const Domain &d, double skin) {
  std::set<std::pair<int, int>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (norm2(d.minimum_image(p.x[i] - p.x[j])) < cut * cut) out.insert({int(i), int(j)});
    }
  return out;
}

Particles random_particles(int n, Rng &rng, const Domain &d) {
  Particles p;
  for (int i = 0; i < n; ++i)
    p.add(i, 0, 0, {rng.uniform(d.lo.x, d.hi.x), rng.uniform(d.lo.y, d.hi.y), rng.uniform(d.lo.z, d.hi.z)}, {},
          rng.uniform(0.5e-3, 1.5e-3), 1000, 0);
  return p;
}

// One process's rebuild: the histories kept row by row, the list built again, carried over.
void rebuild_keeping(NeighborList &list, PairContacts &pairs, Particles &p, const Domain &d) {
  pairs.keep(list, p);
  list.rebuild(p, d);
  pairs.carry_over(list, p, nullptr);
}

}  // namespace

class NeighborListTest : public ::testing::TestWithParam<bool> {};

TEST_P(NeighborListTest, FindsExactlyThePairsWithinTheCutOff) {
  Rng rng(7);
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.03, 0.02, 0.02};
  d.periodic[0] = d.periodic[1] = GetParam();
  Particles p = random_particles(600, rng, d);
  NeighborList list;
  list.set_skin(0.3e-3);
  list.rebuild(p, d);
  std::set<std::pair<int, int>> found;
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const int i = list.owner()[k], j = list.partner()[k];
    EXPECT_LT(p.id[std::size_t(i)], p.id[std::size_t(j)]) << "a pair belongs to its lower id";
    EXPECT_TRUE(found.insert({std::min(i, j), std::max(i, j)}).second) << "pair listed twice";
  }
  EXPECT_EQ(found, brute_force(p, d, 0.3e-3));
  // the transposed index lists every pair once under its partner
  std::size_t total = 0;
  for (std::size_t j = 0; j < p.size(); ++j)
    for (auto m = list.by_partner_first()[j]; m < list.by_partner_first()[j + 1]; ++m) {
      EXPECT_EQ(list.partner()[static_cast<std::size_t>(list.by_partner()[static_cast<std::size_t>(m)])], int(j));
      ++total;
    }
  EXPECT_EQ(total, list.pair_count());
}

// A periodic axis of one or two cells: the cells around a particle's wrap onto the
// same ones, which the sweep must visit once each.
TEST(NeighborList, FindsEachPairOnceWhereAPeriodicAxisHoldsUnderThreeCells) {
  Rng rng(5);
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.005, 0.008, 0.02};  // cells of 3.3 mm at most: 1 along x, 2 along y
  d.periodic[0] = d.periodic[1] = true;
  Particles p = random_particles(120, rng, d);
  NeighborList list;
  list.set_skin(0.3e-3);
  list.rebuild(p, d);
  std::set<std::pair<int, int>> found;
  for (std::size_t k = 0; k < list.pair_count(); ++k)
    EXPECT_TRUE(found.insert({list.owner()[k], list.partner()[k]}).second) << "pair listed twice";
  EXPECT_EQ(found, brute_force(p, d, 0.3e-3));
}

// A tall, mostly empty box: a bunch on the floor and strays up to 1 m, so the cells' count is
// capped and they get longer; y the longer horizontal axis and x periodic, so the cells' layout
// runs slowest along y and its runs of cells break where x wraps.
TEST(NeighborList, FindsExactlyThePairsInATallSparseBoxWhoseCellsAreCapped) {
  Rng rng(13);
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.01, 0.03, 1.0};
  d.periodic[0] = true;
  Domain floor = d;
  floor.hi.z = 0.01;
  Particles p = random_particles(500, rng, floor);
  Particles strays = random_particles(100, rng, d);
  for (std::size_t i = 0; i < strays.size(); ++i)
    p.add(500 + static_cast<std::int64_t>(i), 0, 0, strays.x[i], {}, strays.radius[i], 1000, 0);
  NeighborList list;
  list.set_skin(0.3e-3);
  list.rebuild(p, d);
  std::set<std::pair<int, int>> found;
  for (std::size_t k = 0; k < list.pair_count(); ++k)
    EXPECT_TRUE(found.insert({list.owner()[k], list.partner()[k]}).second) << "pair listed twice";
  EXPECT_EQ(found, brute_force(p, d, 0.3e-3));
}

// The sums over a particle's partners run in id order whatever the storage order:
// what makes the results the same on any rank count.
TEST(NeighborList, RowsRunInIdOrderWhateverTheStorageOrder) {
  Rng rng(11);
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.02, 0.02, 0.02};
  d.periodic[0] = true;
  Particles p = random_particles(500, rng, d);
  for (std::size_t i = 0; i < p.size(); ++i) p.id[i] = static_cast<std::int64_t>((i * 7919) % p.size());  // shuffled ids
  NeighborList list;
  list.set_skin(0.5e-3);
  list.rebuild(p, d);
  ASSERT_GT(list.pair_count(), 500u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (auto k = list.first()[i]; k < list.first()[i + 1]; ++k) {
      EXPECT_EQ(list.owner()[std::size_t(k)], int(i));
      if (k > list.first()[i]) {
        EXPECT_LT(p.id[std::size_t(list.partner()[std::size_t(k - 1)])], p.id[std::size_t(list.partner()[std::size_t(k)])]);
      }
    }
    for (auto m = list.by_partner_first()[i] + 1; m < list.by_partner_first()[i + 1]; ++m)
      EXPECT_LT(p.id[std::size_t(list.owner()[std::size_t(list.by_partner()[std::size_t(m - 1)])])],
                p.id[std::size_t(list.owner()[std::size_t(list.by_partner()[std::size_t(m)])])]);
  }
}

INSTANTIATE_TEST_SUITE_P(Periodic, NeighborListTest, ::testing::Values(false, true));

TEST(PairContacts, HistorySurvivesARebuild) {
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.02, 0.02, 0.02};
  Particles p;
  p.add(0, 0, 0, {0.01, 0.01, 0.01}, {}, 1e-3, 1000, 0);
  p.add(1, 0, 0, {0.0119, 0.01, 0.01}, {}, 1e-3, 1000, 0);
  p.add(2, 0, 0, {0.005, 0.005, 0.005}, {}, 1e-3, 1000, 0);
  NeighborList list;
  const std::vector<PairContact> no_contacts;
  list.set_skin(0.2e-3);
  list.rebuild(p, d);
  PairContacts pairs;
  pairs.carry_over(list, p, &no_contacts);
  ASSERT_EQ(list.pair_count(), 1u);
  pairs[0].xi = {1e-6, 2e-6, 3e-6};
  pairs[0].area = 1e-9;
  p.x[2] = {0.01095, 0.0119, 0.01};  // a third particle comes close: the list changes
  EXPECT_TRUE(list.needs_rebuild(p, p.size()));
  rebuild_keeping(list, pairs, p, d);
  ASSERT_EQ(list.pair_count(), 3u);
  for (std::size_t k = 0; k < list.pair_count(); ++k) {
    const bool old_pair = list.owner()[k] == 0 && list.partner()[k] == 1;
    EXPECT_EQ(pairs[k].xi.y, old_pair ? 2e-6 : 0.0);
    EXPECT_EQ(pairs[k].area, old_pair ? 1e-9 : 0.0);
  }
}

// The rebuild test reads the listed positions in single precision. Far from the origin a float's
// rounding is a fair part of the skin, so a particle that moved just past skin/2 must still be
// caught there, in every direction, and one that moved a quarter of the skin near it must not.
TEST(NeighborList, RebuildTestCatchesAMovePastHalfTheSkinWhateverTheRounding) {
  Rng rng(11);
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {2000, 2000, 2000};
  const double skin = 0.3e-3;
  Particles p;
  for (int i = 0; i < 400; ++i)  // positions where a float's half ulp is 4e-6 to 8e-6 m
    p.add(i, 0, 0, {100 + 90 * rng.uniform(), 100 + 90 * rng.uniform(), 100 + 90 * rng.uniform()}, {}, 1e-3, 1000, 0);
  NeighborList list;
  list.set_skin(skin);
  list.rebuild(p, d);
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 u{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
    u = u * (1 / norm(u));
    EXPECT_TRUE(list.moved_too_far(i, p.x_listed[i] + (0.5 * skin * (1 + 1e-9)) * u)) << i;
    EXPECT_FALSE(list.moved_too_far(i, p.x_listed[i])) << i;
  }
  Particles q;  // near the origin the rounding is far below the skin
  for (int i = 0; i < 400; ++i) q.add(i, 0, 0, {rng.uniform(), rng.uniform(), rng.uniform()}, {}, 1e-3, 1000, 0);
  list.rebuild(q, d);
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_FALSE(list.moved_too_far(i, q.x_listed[i] + Vec3{0.25 * skin, 0, 0})) << i;
    EXPECT_TRUE(list.moved_too_far(i, q.x_listed[i] + Vec3{0, 0.5001 * skin, 0})) << i;
  }
}

// One process carries the histories over from the list it replaces (keep); under MPI they come
// by id. Both must give the same list with the same histories, whatever the ids.
TEST(PairContacts, KeepingThemRowByRowMatchesCarryingThemById) {
  Rng rng(5);
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {0.02, 0.02, 0.02};
  d.periodic[0] = d.periodic[1] = true;
  Particles p = random_particles(800, rng, d);
  for (std::size_t i = 0; i < p.size(); ++i) p.id[i] = static_cast<std::int64_t>((i * 7919) % p.size());  // shuffled ids
  CellLayout layout;
  layout.wrap[0] = layout.wrap[1] = true;
  NeighborList keeping, by_id;
  PairContacts keeping_pairs, by_id_pairs;
  const std::vector<PairContact> none;
  keeping.set_skin(0.6e-3);
  by_id.set_skin(0.6e-3);
  auto place = [&] {
    for (std::size_t i = 0; i < p.size(); ++i) {
      d.wrap(p.x[i]);
      p.x_listed[i] = p.x[i];
    }
  };
  place();
  keeping.build(p, d, p.size(), layout);
  by_id.build(p, d, p.size(), layout);
  keeping_pairs.carry_over(keeping, p, &none);
  by_id_pairs.carry_over(by_id, p, &none);
  for (int round = 0; round < 3; ++round) {
    // a history on every other pair, in both lists alike
    ASSERT_EQ(keeping.pair_count(), by_id.pair_count());
    for (std::size_t k = 0; k < keeping.pair_count(); k += 2) {
      ContactHistory h;
      h.xi = {rng.uniform(-1e-6, 1e-6), rng.uniform(-1e-6, 1e-6), 0};
      h.area = rng.uniform(0, 1e-9);
      h.area_peak = 2 * h.area;
      keeping_pairs[k] = by_id_pairs[k] = h;
    }
    for (std::size_t i = 0; i < p.size(); ++i)  // everyone moves by up to half the skin
      p.x[i] += Vec3{rng.uniform(-1.5e-4, 1.5e-4), rng.uniform(-1.5e-4, 1.5e-4), rng.uniform(-1.5e-4, 1.5e-4)};
    const std::vector<PairContact> contacts = by_id_pairs.contacts(by_id, p, p.size());
    keeping_pairs.keep(keeping, p);
    ASSERT_GT(contacts.size(), 100u);
    place();
    keeping.build(p, d, p.size(), layout);
    keeping_pairs.carry_over(keeping, p, nullptr);
    by_id.build(p, d, p.size(), layout);
    by_id_pairs.carry_over(by_id, p, &contacts);
    ASSERT_EQ(keeping.partner(), by_id.partner());
    ASSERT_EQ(keeping.owner(), by_id.owner());
    std::size_t carried = 0;
    for (std::size_t k = 0; k < keeping.pair_count(); ++k) {
      const ContactHistory &a = keeping_pairs[k], &b = by_id_pairs[k];
      EXPECT_TRUE(a.xi.x == b.xi.x && a.xi.y == b.xi.y && a.xi.z == b.xi.z && a.area == b.area &&
                  a.area_peak == b.area_peak)
          << "pair " << k << " in round " << round;
      carried += holds_history(a);
    }
    EXPECT_GT(carried, contacts.size() / 2) << "most histories survive a move within the skin";
  }
}
