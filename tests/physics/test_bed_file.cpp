// A bed read from a file (placement.from_csv): inside, its particles are numbered by where they
// lie, not by the file's ids, which stay theirs in every output and checkpoint.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <omp.h>

#include "core/rng.hpp"
#include "io/binary.hpp"
#include "io/particles_csv.hpp"
#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

namespace {

// A box of two materials, shaken, with charging on; the grains come from a file
const char *kBox = R"([simulation]
dt = "1 us"
seed = 4
[[material]]
name = "A"
density = 1140
youngs_modulus = 2.7e9
poisson_ratio = 0.39
work_function = "4.3 eV"
[[material]]
name = "B"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.37
work_function = "4.8 eV"
[contact]
restitution = 0.7
friction = 0.4
[container]
size = ["26 mm", "26 mm", "60 mm"]
material = "A"
[[container.vibration]]
amplitude = "0.4 mm"
frequency = "60 Hz"
[[species]]
name = "a"
material = "A"
count = 1
radius = "1.5 mm"
[[species]]
name = "b"
material = "B"
count = 1
radius = "1.5 mm"
[charging]
enabled = true
speedup = 100
)";

// 512 grains of 1.5 mm on a cubic lattice, the two species in turn, each pressed 3 um into its
// neighbours and the bottom layer into the floor, jittered by a micrometre: from the first step
// every grain's force and charge sum several contacts, so their order shows in the bits
Particles pressed_lattice(const Scenario &sc) {
  const double r = 1.5e-3, pitch = 2 * r - 3e-6;
  Rng rng(7);
  Particles p;
  std::int64_t id = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i, ++id) {
        const Vec3 x{1.5e-3 + r + i * pitch + rng.uniform(-1e-6, 1e-6), 1.5e-3 + r + j * pitch + rng.uniform(-1e-6, 1e-6),
                     r - 3e-6 + k * pitch + rng.uniform(-1e-6, 1e-6)};
        const int sp = static_cast<int>(id % 2);
        const int mat = sc.species[static_cast<std::size_t>(sp)].material;
        p.add(id, sp, mat, x, Vec3{}, r, sc.materials[static_cast<std::size_t>(mat)].density, 0.0);
      }
  return p;
}

std::filesystem::path scratch(const std::string &name) {
  const auto dir = std::filesystem::temp_directory_path() / "tribodem_test_bed_file";
  std::filesystem::create_directories(dir);
  return dir / name;
}

// The grains in a file: in the order `order` gives (row k: grain order[k]), under
// the ids `label_of(grain)`.
std::filesystem::path write_bed(const std::string &name, const Particles &p, const Scenario &sc,
                                const std::vector<std::size_t> &order, std::int64_t (*label_of)(std::int64_t)) {
  Particles file = p;
  file.for_each_field([&](auto &a) {
    auto copy = a;
    for (std::size_t k = 0; k < order.size(); ++k) a[k] = copy[order[k]];
  });
  for (std::size_t k = 0; k < file.size(); ++k) file.label[k] = label_of(file.id[k]);
  const auto path = scratch(name);
  std::ofstream(path) << particles_csv(file, sc);
  return path;
}

Scenario from_file(const std::filesystem::path &csv) {
  return parse_scenario(kBox, "box", {"placement.from_csv=\"" + csv.string() + "\""});
}

// Each grain's position, velocity, spin and (`charge`) charge, by the grain it was in the lattice
// (`grain_of(label)`), bit for bit
using ByGrain = std::map<std::int64_t, std::vector<double>>;
ByGrain by_grain(const Particles &p, std::int64_t (*grain_of)(std::int64_t), bool charge = true) {
  ByGrain out;
  for (std::size_t i = 0; i < p.size(); ++i)
    out[grain_of(p.label[i])] = {p.x[i].x, p.x[i].y, p.x[i].z, p.v[i].x, p.v[i].y, p.v[i].z,
                                 p.w[i].x, p.w[i].y, p.w[i].z, charge ? p.charge[i] : 0.0};
  return out;
}

std::int64_t same(std::int64_t id) { return id; }
std::int64_t scrambled(std::int64_t id) { return 500000 - 37 * id; }
std::int64_t unscrambled(std::int64_t label) { return (500000 - label) / 37; }

}  // namespace

// The same grains, listed in another order under other ids, move and charge bit for bit alike:
// the order of every sum follows where the grains lie. (Were it the file's ids, the sums would
// run in another order and round otherwise.)
TEST(BedFile, TheSameGrainsUnderOtherIdsInAnotherOrderGiveTheSameBits) {
  omp_set_num_threads(1);
  const Scenario box_sc = parse_scenario(kBox, "box");
  const Particles lattice = pressed_lattice(box_sc);
  std::vector<std::size_t> in_order(lattice.size()), shuffled(lattice.size());
  std::iota(in_order.begin(), in_order.end(), 0);
  shuffled = in_order;
  Rng rng(11);
  for (std::size_t k = shuffled.size(); k > 1; --k) std::swap(shuffled[k - 1], shuffled[rng.below(k)]);
  const auto plain_csv = write_bed("plain.csv", lattice, box_sc, in_order, same);
  const auto shuffled_csv = write_bed("shuffled.csv", lattice, box_sc, shuffled, scrambled);

  const Scenario plain_sc = from_file(plain_csv), shuffled_sc = from_file(shuffled_csv);
  Simulation a(plain_sc), b(shuffled_sc);
  // read in: each grain where the file put it, under the file's id (the charges exchanged as the
  // first contacts open are not the file's)
  EXPECT_TRUE(by_grain(a.particles(), same, false) == by_grain(lattice, same, false));
  EXPECT_TRUE(by_grain(b.particles(), unscrambled, false) == by_grain(lattice, same, false));
  for (int s = 0; s < 500; ++s) {
    a.step();
    b.step();
    if (s == 0) {
      EXPECT_GT(a.gather().contacts_particle, 1000);  // (sums of several terms)
    }
  }
  const ByGrain moved = by_grain(a.particles(), same);
  EXPECT_FALSE(moved == by_grain(lattice, same));
  EXPECT_TRUE(by_grain(b.particles(), unscrambled) == moved);
  // the particles file a run writes shows the ids of the file it read
  const auto out = scratch("written.csv");
  std::ofstream(out) << particles_csv(b.particles(), shuffled_sc);
  EXPECT_TRUE(by_grain(read_particles_csv(shuffled_sc, out), unscrambled, false) == by_grain(b.particles(), unscrambled, false));
  omp_set_num_threads(2);
}

// A checkpoint keeps each grain's file id: resumed, the run goes on bit for bit under the same ids.
TEST(BedFile, ACheckpointKeepsTheFilesIds) {
  omp_set_num_threads(1);
  const Scenario box_sc = parse_scenario(kBox, "box");
  const Particles lattice = pressed_lattice(box_sc);
  std::vector<std::size_t> backwards(lattice.size());
  std::iota(backwards.rbegin(), backwards.rend(), 0);
  const Scenario sc = from_file(write_bed("backwards.csv", lattice, box_sc, backwards, scrambled));
  Simulation run(sc);
  for (int s = 0; s < 200; ++s) run.step();
  ByteWriter w;
  run.save(w);
  ByteReader r(w.bytes().data(), w.bytes().size(), "checkpoint in memory");
  Simulation resumed(sc, r);
  for (int s = 0; s < 200; ++s) {
    run.step();
    resumed.step();
  }
  const ByGrain expect = by_grain(run.particles(), unscrambled);
  EXPECT_EQ(expect.size(), lattice.size());
  EXPECT_TRUE(by_grain(resumed.particles(), unscrambled) == expect);
  omp_set_num_threads(2);
}

// A bed on a floor that starts its vibration below its rest point (the benchmark's: origin 1 mm
// up, phase -90 deg, so the floor is at z = 0 at time zero) is read where the floor is then: the
// grains resting on it are accepted, and one sunk into it is refused at its row.
TEST(BedFile, IsCheckedAgainstTheFloorWhereItStandsAtTimeZero) {
  const std::vector<std::string> below = {"container.origin=[0.0, 0.0, 0.001]", "container.vibration.0.amplitude=0.001",
                                          "container.vibration.0.phase=-1.5707963267948966"};
  Scenario sc = parse_scenario(kBox, "box", below);
  const Particles p = pressed_lattice(sc);  // the bottom layer 3 um into z = 0
  const auto csv = write_bed("below_rest.csv", p, sc, [&] {
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), 0);
    return order;
  }(), same);
  std::vector<std::string> read = below;
  read.push_back("placement.from_csv=\"" + csv.string() + "\"");
  EXPECT_NO_THROW(Simulation(parse_scenario(kBox, "box", read)));
  read[0] = "container.origin=[0.0, 0.0, 0.0014]";  // the floor at 0.4 mm: the bottom layer 27 % into it
  try {
    Simulation sim(parse_scenario(kBox, "box", read));
    FAIL() << "a grain sunk into the floor at time zero was accepted";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("into face z-"), std::string::npos) << e.what();
  }
}
