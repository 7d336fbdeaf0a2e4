#include "run/outputs.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/particles_csv.hpp"

namespace tribo {

RunOutputs::RunOutputs(std::filesystem::path dir, const Simulation &sim, bool fresh)
    : dir_(std::move(dir)), particles_pvd_(dir_ / "particles.pvd"), walls_pvd_(dir_ / "walls.pvd"),
      field_pvd_(dir_ / "field.pvd"), flow_(dir_, sim, fresh) {
  for (const char *sub : {"particles", "snapshots", "histograms"}) {
    std::error_code ec;
    std::filesystem::create_directories(dir_ / sub, ec);
    if (ec || !std::filesystem::is_directory(dir_ / sub))
      throw Error(fmt::format("cannot create '{}': {}", (dir_ / sub).string(), ec ? ec.message() : "not a folder"));
  }
  if (!fresh) return;
  // every CSV opens with its header (pandas.read_csv(path) as is); the version,
  // charging and its speedup are in run.json
  std::string head = "time_s,ke_translational_J,ke_rotational_J,com_height_m,top_height_m,contacts_particle,"
                            "contacts_wall,container_offset_z_m";
  for (const auto &w : sim.walls()) head += fmt::format(",force_{}_N", w.name);
  head += ",particle_charge_C";
  for (const auto &w : sim.walls()) head += fmt::format(",charge_{}_C", w.name);
  head += ",charge_to_ground_C,max_surface_field_V_per_m\n";
  series_.create(dir_ / "series.csv", head);
  species_.create(dir_ / "species.csv",
                  "time_s,species,count,mean_charge_C,charge_to_mass_nC_per_g,std_charge_C,min_charge_C,max_charge_C\n");
}

Observables RunOutputs::series_row(const Simulation &sim, const RunState &st) {
  const Observables o = sim.observe(st);
  std::string row;
  fmt::format_to(std::back_inserter(row), "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.9g}", o.time, o.ke_translational,
                 o.ke_rotational, o.com_height, o.top_height, o.contacts_particle, o.contacts_wall, o.container_offset.z);
  for (double f : o.wall_normal_force) fmt::format_to(std::back_inserter(row), ",{:.9g}", f);
  // charges with every digit, so that their sum can be checked to round-off from the file
  fmt::format_to(std::back_inserter(row), ",{:.17g}", o.particle_charge);
  for (double q : o.wall_charge) fmt::format_to(std::back_inserter(row), ",{:.17g}", q);
  fmt::format_to(std::back_inserter(row), ",{:.17g},{:.6g}\n", o.charge_to_ground, o.max_surface_field);
  series_.append(row);
  species_rows(sim, st);
  collisions(sim, st);
  return o;
}

void RunOutputs::species_rows(const Simulation &sim, const RunState &st) {
  const auto &p = st.particles;
  const auto &sc = sim.scenario();
  std::string rows;
  for (std::size_t s = 0; s < sc.species.size(); ++s) {
    std::int64_t count = 0;
    double sum = 0, sum2 = 0, mass = 0, lo = 0, hi = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.species[i] != static_cast<int>(s)) continue;
      const double q = p.charge[i];
      lo = count == 0 ? q : std::min(lo, q);
      hi = count == 0 ? q : std::max(hi, q);
      ++count;
      sum += q;
      sum2 += q * q;
      mass += p.mass[i];
    }
    const double mean = count ? sum / static_cast<double>(count) : 0.0;
    const double var = count ? std::max(0.0, sum2 / static_cast<double>(count) - mean * mean) : 0.0;
    // as a Faraday pail reports it: the species' total charge over its total mass, 1 C/kg = 1e6 nC/g
    const double q_over_m = mass > 0 ? sum / mass * 1e6 : 0.0;
    if (count == 0) {  // none in the domain (yet, or any more: fed and departed grains): no figures
      fmt::format_to(std::back_inserter(rows), "{:.9g},{},0,,,,,\n", sim.time(), sc.species[s].name);
      continue;
    }
    fmt::format_to(std::back_inserter(rows), "{:.9g},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", sim.time(),
                   sc.species[s].name, count, mean, q_over_m, std::sqrt(var), lo, hi);
  }
  species_.append(rows);
}

void RunOutputs::collisions(const Simulation &sim, const RunState &st) {
  const auto &sc = sim.scenario();
  const auto &c = st.collisions;
  std::vector<double> count(sc.species.size(), 0.0);
  for (int s : st.particles.species) count[static_cast<std::size_t>(s)] += 1;
  const double t = sim.time();
  // collisions since time zero, by pair type; rates are per particle of each side per second
  std::string out =
      "pair,first,second,collisions,rate_first_per_s,rate_second_per_s,mean_peak_contact_area_m2\n";
  auto rate = [&](std::int64_t n, double particles, double share) {
    return (t > 0 && particles > 0) ? share * static_cast<double>(n) / (particles * t) : 0.0;
  };
  auto mean_peak = [&](int k) {
    const auto ended = c.ended[static_cast<std::size_t>(k)];
    return ended ? static_cast<double>(c.peak_area_sum[static_cast<std::size_t>(k)]) * CollisionCounts::kAreaUnit /
                       static_cast<double>(ended)
                 : 0.0;
  };
  const int ns = static_cast<int>(sc.species.size());
  for (int a = 0; a < ns; ++a)
    for (int b = a; b < ns; ++b) {
      const int k = c.pair_type(a, b);
      const auto n = c.started[static_cast<std::size_t>(k)];
      const auto &na = sc.species[static_cast<std::size_t>(a)].name, &nb = sc.species[static_cast<std::size_t>(b)].name;
      const double share = a == b ? 2.0 : 1.0;  // a collision of two grains of one species counts for both
      fmt::format_to(std::back_inserter(out), "{}-{},{},{},{},{:.6g},{:.6g},{:.6g}\n", na, nb, na, nb, n,
                     rate(n, count[static_cast<std::size_t>(a)], share), rate(n, count[static_cast<std::size_t>(b)], share),
                     mean_peak(k));
    }
  for (int a = 0; a < ns; ++a)
    for (std::size_t w = 0; w < sim.walls().size(); ++w) {
      const int k = c.wall_type(a, static_cast<int>(w));
      const auto n = c.started[static_cast<std::size_t>(k)];
      const auto &na = sc.species[static_cast<std::size_t>(a)].name;
      const auto &wn = sim.walls()[w].name;
      fmt::format_to(std::back_inserter(out), "{}-wall {},{},wall {},{},{:.6g},,{:.6g}\n", na, wn, na, wn, n,
                     rate(n, count[static_cast<std::size_t>(a)], 1.0), mean_peak(k));
    }
  write_file_atomically(dir_ / "collisions.csv", out);
}

void RunOutputs::histogram(const Simulation &sim, const RunState &st, int index) {
  const auto &p = st.particles;
  const auto &sc = sim.scenario();
  const int bins = sc.histogram_bins;
  // one range for all species, so that their histograms can be laid over each other
  double lo = 0, hi = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo = std::min(lo, p.charge[i]);
    hi = std::max(hi, p.charge[i]);
  }
  if (hi - lo <= 0) { lo -= 1e-18; hi += 1e-18; }
  const double width = (hi - lo) / bins;
  std::vector<std::int64_t> counts(sc.species.size() * static_cast<std::size_t>(bins), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int b = std::clamp(static_cast<int>((p.charge[i] - lo) / width), 0, bins - 1);
    ++counts[static_cast<std::size_t>(p.species[i] * bins + b)];
  }
  std::string out = "time_s,species,bin_low_C,bin_high_C,count\n";
  for (std::size_t s = 0; s < sc.species.size(); ++s)
    for (int b = 0; b < bins; ++b)
      fmt::format_to(std::back_inserter(out), "{:.9g},{},{:.9g},{:.9g},{}\n", sim.time(), sc.species[s].name, lo + b * width,
                     lo + (b + 1) * width, counts[s * static_cast<std::size_t>(bins) + static_cast<std::size_t>(b)]);
  write_file_atomically(dir_ / "histograms" / fmt::format("{:06d}.csv", index), out);
}

void RunOutputs::particles_csv(const Simulation &sim, const RunState &st) {
  write_file_atomically(dir_ / "particles" / fmt::format("{:06d}.csv", csv_count_++),
                        tribo::particles_csv(st.particles, sim.scenario(), sim.time()));
}

std::string RunOutputs::latest_particles_csv() const {
  return csv_count_ ? fmt::format("particles/{:06d}.csv", csv_count_ - 1) : std::string();
}

std::string RunOutputs::latest_particles_vtp() const {
  return snapshot_count_ ? fmt::format("snapshots/particles_{:06d}.vtp", snapshot_count_ - 1) : std::string();
}

std::string RunOutputs::latest_walls_vtp() const {
  return snapshot_count_ ? fmt::format("snapshots/walls_{:06d}.vtp", snapshot_count_ - 1) : std::string();
}

void RunOutputs::snapshot(const Simulation &sim, const RunState &st) {
  const std::string pname = fmt::format("snapshots/particles_{:06d}.vtp", snapshot_count_);
  const std::string wname = fmt::format("snapshots/walls_{:06d}.vtp", snapshot_count_);
  histogram(sim, st, snapshot_count_);
  ++snapshot_count_;
  std::vector<std::string> names;
  for (const auto &s : sim.scenario().species) names.push_back(s.name);
  write_file_atomically(dir_ / pname, particles_vtp(st.particles, names));
  const auto &c = sim.scenario().container;
  write_file_atomically(dir_ / wname, walls_vtp(sim.walls(), sim.wall_points(), c.origin, c.size,
                                                std::max({c.size.x, c.size.y, c.size.z}), sim.wall_charges(st)));
  particles_pvd_.add(sim.time(), pname);
  walls_pvd_.add(sim.time(), wname);
  GridView grid;
  if (sim.field_grid(grid)) {
    const std::string fname = fmt::format("snapshots/field_{:06d}.vti", snapshot_count_ - 1);
    write_file_atomically(dir_ / fname, grid_vti(grid, [&](const Vec3 &x) { return sim.external_field(x); }));
    field_pvd_.add(sim.time(), fname);
  }
}

}  // namespace tribo

namespace tribo {

void RunOutputs::save(ByteWriter &w) {
  // the rows the checkpoint counts are on disk before it is
  series_.sync();
  species_.sync();
  w.value<std::uint64_t>(series_.size());
  w.value<std::uint64_t>(species_.size());
  w.value(csv_count_);
  w.value(snapshot_count_);
  for (const auto *pvd : {&particles_pvd_, &walls_pvd_, &field_pvd_}) {
    w.value<std::uint64_t>(pvd->entries().size());
    for (const auto &[t, f] : pvd->entries()) {
      w.value(t);
      w.string(f);
    }
  }
  flow_.save(w);
}

void RunOutputs::load(ByteReader &r) {
  const auto series_length = r.value<std::uint64_t>();
  const auto species_length = r.value<std::uint64_t>();
  series_.reopen(dir_ / "series.csv", series_length);
  species_.reopen(dir_ / "species.csv", species_length);
  csv_count_ = r.value<int>();
  snapshot_count_ = r.value<int>();
  for (auto *pvd : {&particles_pvd_, &walls_pvd_, &field_pvd_}) {
    std::vector<std::pair<double, std::string>> entries;
    const auto n = r.value<std::uint64_t>();
    for (std::uint64_t k = 0; k < n; ++k) {
      const double t = r.value<double>();
      entries.emplace_back(t, r.string());
    }
    pvd->restore(std::move(entries));
  }
  flow_.load(r);
}

}  // namespace tribo
