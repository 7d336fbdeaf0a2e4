// Micro-benchmarks of the step's parts, with counters in ns per item:
// the contact kernel (per contact), the neighbour build (per particle),
// the integration (per particle), a whole step of a resting bed (per particle), the host's
// core-to-core round trip (per round trip), which sets much of what two threads gain, and the
// mesh field of a charged bed (per particle), whole and its short-range part.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <numbers>
#include <thread>

#include <fmt/format.h>

#include "laws/hertz_mindlin.hpp"
#include "contact/pair_batch.hpp"
#include "contact/pair_contacts.hpp"
#include "laws/restitution.hpp"
#include "field/mesh_solver.hpp"
#include "field/short_range.hpp"
#include "integrate/verlet.hpp"
#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

using namespace tribo;

namespace {

std::string bed_scenario(int n) {
  return fmt::format(R"([simulation]
dt = "1 us"
[[material]]
name = "grain"
density = 1200
youngs_modulus = 2.4e9
poisson_ratio = 0.35
[container]
size = [{0}, {0}, 0.3]
periodic = ["x", "y"]
material = "grain"
[[species]]
name = "grain"
material = "grain"
count = {1}
radius = 1.5e-3
[neighbor]
skin = 3e-4
)", 0.04 * std::sqrt(n / 2000.0), n);
}

// A bed that has fallen and come to rest enough to have its contacts.
struct Bed {
  std::unique_ptr<Simulation> sim;
  const Scenario &sc;  // the simulation's
  explicit Bed(int n) : sim(std::make_unique<Simulation>(parse_scenario(bed_scenario(n), "bench"))), sc(sim->scenario()) {
    sim->settle(0.03);
  }
};

Bed &bed(int n) {
  static std::map<int, std::unique_ptr<Bed>> beds;
  auto &b = beds[n];
  if (!b) b = std::make_unique<Bed>(n);
  return *b;
}


// ns per item as a counter: Google Benchmark inverts the rate of (items * 1e-9) per second.
void ns_per_item(benchmark::State &state, double items_per_iteration) {
  state.SetItemsProcessed(static_cast<std::int64_t>(items_per_iteration) * state.iterations());
  state.counters["ns_per_item"] = benchmark::Counter(items_per_iteration * 1e-9,
                                                     benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

// Two 3 mm grains of the bench bed's material, e = 0.8, friction 0.5.
static PairMaterial grain_pair() {
  PairMaterial pm;
  pm.e_star = 1.37e9;
  pm.g_star = 0.5e9;
  pm.set_damping(alpha_for_restitution(kHertzDamping, 0.8));
  pm.friction = 0.5;
  return pm;
}

static void BM_HertzMindlinKernel(benchmark::State &state) {
  const PairMaterial pm = grain_pair();
  ContactGeometry g{1e-6, {0, 0, 1}, {0.01, 0.02, -0.1}, {1, 2, 3}, 7.5e-4, 8.5e-6};
  ContactHistory h;
  for (auto _ : state) {
    for (int k = 0; k < 1000; ++k) {
      g.delta = 1e-6 + 1e-9 * k;
      const ContactForce f = HertzMindlin::force(pm, g, h, 1e-6);
      benchmark::DoNotOptimize(f);
    }
  }
  ns_per_item(state, 1000);
}
BENCHMARK(BM_HertzMindlinKernel);

// The same law on batches of contacts, as the pair loop runs it (vector instructions).
static void BM_HertzMindlinBatch(benchmark::State &state) {
  const PairMaterial pm = grain_pair();
  PairBatch b;
  b.n = PairBatch::kSize;
  for (int q = 0; q < b.n; ++q) {
    b.dx[q] = 0, b.dy[q] = 0, b.dz[q] = 3e-3 - 1e-6 - 1e-9 * q;
    b.ri[q] = b.rj[q] = 1.5e-3;
    b.mi[q] = b.mj[q] = 1.7e-5;
    b.vx[q] = 0.01, b.vy[q] = 0.02, b.vz[q] = -0.1;
    b.wix[q] = 1, b.wiy[q] = 2, b.wiz[q] = 3, b.wjx[q] = b.wjy[q] = b.wjz[q] = 0;
    b.xix[q] = b.xiy[q] = b.xiz[q] = 0;
    b.set_material(q, pm);
  }
  for (auto _ : state) {
    pair_forces<HertzMindlin>(b, 1e-6);
    benchmark::DoNotOptimize(b.fx[0]);
    benchmark::ClobberMemory();
  }
  ns_per_item(state, PairBatch::kSize);
}
BENCHMARK(BM_HertzMindlinBatch);

static void BM_NeighborBuild(benchmark::State &state) {
  Bed &b = bed(static_cast<int>(state.range(0)));
  NeighborList list;
  list.set_skin(3e-4);
  Domain d;
  d.lo = b.sc.container.origin;
  d.hi = b.sc.container.origin + b.sc.container.size;
  d.periodic[0] = d.periodic[1] = true;
  Particles p = b.sim->particles();
  PairContacts pairs;  // the rebuild as a run does it: the histories kept and carried over
  list.rebuild(p, d);
  const std::vector<PairContact> settled = b.sim->contacts().pair_contacts().contacts(b.sim->neighbors(), p, p.size());
  pairs.carry_over(list, p, &settled);
  for (auto _ : state) {
    pairs.keep(list, p);
    list.rebuild(p, d);
    pairs.carry_over(list, p, nullptr);
  }
  ns_per_item(state, static_cast<double>(state.range(0)));
}
BENCHMARK(BM_NeighborBuild)->Arg(2000)->Arg(20000)->Unit(benchmark::kMicrosecond);

static void BM_Integration(benchmark::State &state) {
  Particles p = bed(static_cast<int>(state.range(0))).sim->particles();
  for (auto _ : state) {
    kick_drift(p, p.size(), 1e-9);
    half_kick(p, p.size(), 1e-9);
  }
  ns_per_item(state, static_cast<double>(state.range(0)));
}
BENCHMARK(BM_Integration)->Arg(2000)->Arg(20000)->Unit(benchmark::kMicrosecond);

static void BM_StepRestingBed(benchmark::State &state) {
  Bed &b = bed(static_cast<int>(state.range(0)));
  for (auto _ : state) b.sim->step();
  ns_per_item(state, static_cast<double>(state.range(0)));
}
BENCHMARK(BM_StepRestingBed)->Arg(2000)->Arg(20000)->Unit(benchmark::kMicrosecond);

// One cache line passed from core 0 to core 1 and back. Two threads gain little where
// this is slow: the pairs that cross from one thread's range into the other's, and the
// shares pass 2 reads, each cost a line moved between the cores (on this shared host it
// measured 420 to 540 ns through a session).
static void BM_CoreToCoreRoundTrip(benchmark::State &state) {
  if (std::thread::hardware_concurrency() < 2) {
    state.SkipWithError("needs two cores");
    return;
  }
  auto pin = [](int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  };
  constexpr int kTrips = 10000;
  alignas(64) std::atomic<std::int64_t> ball{0};
  std::atomic<bool> stop{false};
  std::thread partner([&] {
    pin(1);
    std::int64_t seen = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      const std::int64_t v = ball.load(std::memory_order_acquire);
      if (v > seen && v % 2 == 1) {
        seen = v + 1;
        ball.store(seen, std::memory_order_release);
      }
    }
  });
  cpu_set_t before;
  pthread_getaffinity_np(pthread_self(), sizeof before, &before);
  pin(0);
  std::int64_t v = 0;
  for (auto _ : state)
    for (int k = 0; k < kTrips; ++k) {
      ball.store(++v, std::memory_order_release);
      ++v;
      while (ball.load(std::memory_order_acquire) != v) {}
    }
  stop = true;
  partner.join();
  pthread_setaffinity_np(pthread_self(), sizeof before, &before);  // the benchmarks after it run anywhere
  ns_per_item(state, kTrips);
}
BENCHMARK(BM_CoreToCoreRoundTrip)->Unit(benchmark::kMicrosecond);

// The mesh field's short-range (erfc) part on the resting bed, every grain charged,
// at a cut-off of 8 radii (the default was that until the cost model; it now takes 7.5 on this
// bed) and accuracy 1e-4, the bed on a grounded floor
// (its images): ns per particle for one evaluation. The second argument: 0 the fastest code the
// processor runs (AVX-512, else AVX2), 2 one lane at a time (ShortRangeField::Sum).
static void BM_ShortRangeField(benchmark::State &state) {
  Bed &b = bed(static_cast<int>(state.range(0)));
  Particles p = b.sim->particles();
  for (std::size_t i = 0; i < p.size(); ++i) p.charge[i] = (i % 2 ? -5e-12 : 3e-12);
  const double rc = 8 * 1.5e-3;
  PeriodicAxes axes;
  for (int k = 0; k < 2; ++k) {
    axes.periodic[k] = true;
    axes.lo[k] = b.sc.container.origin[k];
    axes.length[k] = b.sc.container.size[k];
  }
  ShortRangeField field(rc, std::sqrt(std::log(1e4)) / rc, axes);
  field.use_sum(static_cast<ShortRangeField::Sum>(state.range(1)));
  const std::vector<ConductingPlane> floor{{b.sc.container.origin, Vec3{0, 0, 1}}};
  std::vector<Vec3> e(p.size());
  for (auto _ : state) {
    field.add(p, floor, e);
    benchmark::DoNotOptimize(e.data());
  }
  ns_per_item(state, static_cast<double>(p.size()));
}
BENCHMARK(BM_ShortRangeField)->Args({20000, 0})->Args({20000, 2})->Unit(benchmark::kMillisecond);

// One evaluation of the whole mesh field on the same charged bed, as a run makes it: periodic in
// x and y, the grounded floor's images, an open top, the default accuracy and cut-off (spread,
// transforms, gather, self-force correction and the short-range part): ns per particle.
static void BM_MeshField(benchmark::State &state) {
  Bed &b = bed(static_cast<int>(state.range(0)));
  Particles p = b.sim->particles();
  double volume = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.charge[i] = (i % 2 ? -5e-12 : 3e-12);
    volume += 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
  }
  Scenario sc = b.sc;
  sc.field_solver = FieldSolverKind::Mesh;
  double top = 0;  // the grid reaches up to the highest grain, as in a run
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x[i].z - sc.container.origin.z);
  MeshParameters chosen;
  const std::unique_ptr<FieldSolver> mesh =
      make_mesh_solver(sc, 1.5e-3, &chosen, nullptr, p.size(), volume, mesh_cover(top, sc.container.size.z));
  const std::vector<ConductingPlane> floor{{b.sc.container.origin, Vec3{0, 0, 1}}};
  std::vector<Vec3> e(p.size());
  for (auto _ : state) {
    mesh->compute(p, floor, e);
    benchmark::DoNotOptimize(e.data());
  }
  state.SetLabel(fmt::format("cut-off {:.3g} m, {} x {} x {} nodes", chosen.cutoff, chosen.nodes[0], chosen.nodes[1],
                             chosen.nodes[2]));
  ns_per_item(state, static_cast<double>(p.size()));
}
BENCHMARK(BM_MeshField)->Arg(20000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
