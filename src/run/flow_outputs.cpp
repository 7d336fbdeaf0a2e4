#include "run/flow_outputs.hpp"

#include <cmath>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/json.hpp"

namespace tribo {

namespace {

// a CSV cell: empty for a figure that does not exist (no grains, nothing fed)
std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string(); }

const std::string &outlet_name(const Scenario &sc, int outlet) {
  static const std::string lost = "lost";
  return outlet == Departure::kLost ? lost : sc.outlets[static_cast<std::size_t>(outlet)].name;
}

}  // namespace

std::string bins_csv(const Scenario &sc, const Flow &flow) {
  std::string out =
      "outlet,bin,species,count,mass_kg,charge_C,charge_to_mass_nC_per_g,purity,recovery,first_s,last_s\n";
  for (const Product &p : collect_products(sc, flow.departures))
    for (std::size_t s = 0; s < sc.species.size(); ++s) {
      const Tally &t = p.species[s];
      fmt::format_to(std::back_inserter(out), "{},{},{},{},{:.9g},{:.9g},{},{},{},{},{}\n", p.outlet, p.bin,
                     sc.species[s].name, t.count, t.mass, t.charge, cell(t.mass > 0 ? t.charge / t.mass * 1e6 : NAN),
                     cell(p.purity(s)), cell(p.recovery(s, flow.fed)), cell(t.count ? t.first : NAN),
                     cell(t.count ? t.last : NAN));
    }
  return out;
}

std::string splitter_csv(const Scenario &sc, const Flow &flow, int points) {
  std::string out = "outlet,splitter_m";
  for (const auto &s : sc.species)
    out += fmt::format(",purity_below_{0},recovery_below_{0},purity_above_{0},recovery_above_{0}", s.name);
  out += "\n";
  for (std::size_t o = 0; o < sc.outlets.size(); ++o)
    for (const SplitPoint &p : splitter_curve(sc, flow.departures, static_cast<int>(o), points)) {
      out += fmt::format("{},{:.9g}", sc.outlets[o].name, p.at);
      for (std::size_t s = 0; s < sc.species.size(); ++s)
        out += fmt::format(",{},{},{},{}", cell(side_purity(p.below, s)), cell(side_recovery(p.below, s, flow.fed)),
                           cell(side_purity(p.above, s)), cell(side_recovery(p.above, s, flow.fed)));
      out += "\n";
    }
  return out;
}

std::string departure_rows(const Scenario &sc, const Flow &flow, std::size_t from, std::size_t to) {
  std::string out;
  for (std::size_t k = from; k < to; ++k) {
    const Departure &d = flow.departures[k];
    const std::string bin = d.bin >= 0 ? sc.bins[static_cast<std::size_t>(d.bin)].name : std::string();
    fmt::format_to(std::back_inserter(out), "{:.9g},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                   d.time, outlet_name(sc, d.outlet), bin, d.label, sc.species[static_cast<std::size_t>(d.species)].name,
                   d.radius, d.mass, d.charge, d.x.x, d.x.y, d.x.z, d.v.x, d.v.y, d.v.z);
  }
  return out;
}

std::string flow_json(const Scenario &sc, const Flow &flow, std::int64_t in_domain) {
  std::int64_t collected = 0;
  for (const Departure &d : flow.departures) collected += d.outlet != Departure::kLost;
  std::string out = fmt::format("{{\"fed\": {}, \"in_domain\": {}, \"collected\": {}, \"lost\": {}, \"fed_species\": [",
                                flow.fed_count(), in_domain, collected, flow.lost_count());
  for (std::size_t s = 0; s < sc.species.size(); ++s)
    out += fmt::format("{}{{\"species\": {}, \"count\": {}, \"mass_kg\": {:.9g}, \"charge_C\": {:.9g}}}", s ? ", " : "",
                       json_string(sc.species[s].name), flow.fed[s].count, JsonNumber{flow.fed[s].mass},
                       JsonNumber{flow.fed[s].charge});
  out += "], \"products\": [";
  bool first = true;
  for (const Product &p : collect_products(sc, flow.departures)) {
    out += fmt::format("{}{{\"outlet\": {}, \"bin\": {}, \"mass_kg\": {:.9g}, \"species\": [", first ? "" : ", ",
                       json_string(p.outlet), json_string(p.bin), JsonNumber{p.mass()});
    first = false;
    for (std::size_t s = 0; s < sc.species.size(); ++s)
      out += fmt::format("{}{{\"species\": {}, \"count\": {}, \"mass_kg\": {:.9g}, \"purity\": {:.6g}, \"recovery\": {:.6g}}}",
                         s ? ", " : "", json_string(sc.species[s].name), p.species[s].count, JsonNumber{p.species[s].mass},
                         JsonNumber{p.purity(s)}, JsonNumber{p.recovery(s, flow.fed)});
    out += "]}";
  }
  return out + "]}";
}

FlowOutputs::FlowOutputs(std::filesystem::path dir, const Simulation &sim, bool fresh)
    : on_(sim.flow().on), dir_(std::move(dir)) {
  if (on_ && fresh)
    departures_.create(dir_ / "departures.csv", "time_s,outlet,bin,id,species,radius,mass_kg,charge_C,x,y,z,vx,vy,vz\n");
}

void FlowOutputs::update(const Simulation &sim) {
  if (!on_) return;
  const Flow &flow = sim.flow();
  departures_.append(departure_rows(sim.scenario(), flow, written_, flow.departures.size()));
  written_ = flow.departures.size();
  write_file_atomically(dir_ / "bins.csv", bins_csv(sim.scenario(), flow));
  if (!sim.scenario().bins.empty()) write_file_atomically(dir_ / "splitter.csv", splitter_csv(sim.scenario(), flow));
}

void FlowOutputs::save(ByteWriter &w) {
  if (on_) departures_.sync();
  w.value<std::uint64_t>(on_ ? departures_.size() : 0);
  w.value(written_);
}

void FlowOutputs::load(ByteReader &r) {
  const auto length = r.value<std::uint64_t>();
  written_ = r.value<std::uint64_t>();
  if (on_) departures_.reopen(dir_ / "departures.csv", length);
}

}  // namespace tribo
