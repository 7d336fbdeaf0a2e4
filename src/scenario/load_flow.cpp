#include "scenario/load_flow.hpp"

#include <algorithm>
#include <regex>

#include <fmt/format.h>

#include "scenario/input_file.hpp"
#include "scenario/names.hpp"
#include "scenario/resolved_read.hpp"

namespace tribo {
namespace {

using namespace resolved;

int axis_of(const std::string &name) { return name[0] - 'x'; }

int species_index(const Scenario &sc, const std::string &name, const std::string &key) {
  for (std::size_t s = 0; s < sc.species.size(); ++s)
    if (sc.species[s].name == name) return static_cast<int>(s);
  std::string known;
  for (const auto &s : sc.species) known += (known.empty() ? "'" : ", '") + s.name + "'";
  throw Error(fmt::format("no species named '{}' (known: {})", name, known), sc.place_of(key), key);
}

// The path as given, else beside the scenario file (as placement.from_csv).
std::filesystem::path near_scenario(const Scenario &sc, const std::string &given) {
  std::filesystem::path p(given);
  if (p.is_relative() && sc.source_file.find('/') != std::string::npos && !std::filesystem::exists(p))
    p = std::filesystem::path(sc.source_file).parent_path() / p;
  return p;
}

// A run folder stands for its final state: the particles CSV its run.json names (the chain
// from a charger to a separator), once that run has completed.
std::filesystem::path final_state_of(const Scenario &sc, const std::filesystem::path &dir, const std::string &key) {
  const std::filesystem::path json = dir / "run.json";
  if (!std::filesystem::is_regular_file(json))
    throw Error(fmt::format("'{}' is a folder without run.json: give a particles CSV or a run folder", dir.string()),
                sc.place_of(key), key);
  const std::string text = read_input(json, kMaxScenarioBytes * 64, "run.json");
  static const std::regex status("\"status\": \"([a-z]+)\""), csv("\"particles_csv\": \"([^\"]+)\"");
  std::smatch m;
  if (!std::regex_search(text, m, status) || m[1] != "completed")
    throw Error(fmt::format("the run in '{}' has not completed (run.json says {}): resume or rerun it first", dir.string(),
                            m.empty() ? "nothing" : "\"" + m[1].str() + "\""),
                sc.place_of(key), key);
  if (!std::regex_search(text, m, csv))
    throw Error(fmt::format("the run in '{}' wrote no particles CSV at its end", dir.string()), sc.place_of(key), key);
  return dir / m[1].str();
}

// The inlet must lie inside the container, so that a grain is placed where the walls hold it.
void check_inlet(const Scenario &sc, const FeederSpec &f, std::size_t i) {
  const Vec3 lo = sc.container.origin, hi = sc.container.origin + sc.container.size;
  for (int k = 0; k < 3; ++k) {
    const bool low = f.inlet_lo[k] < lo[k] || !(f.inlet_lo[k] <= f.inlet_hi[k]);
    const std::string key = fmt::format("feeder[{}].{}", i, low ? "inlet_lo" : "inlet_hi");
    if (!(f.inlet_lo[k] <= f.inlet_hi[k]))
      throw Error(fmt::format("feeder '{}': inlet_lo.{} = {:g} m is above inlet_hi.{} = {:g} m", f.name, "xyz"[k],
                              f.inlet_lo[k], "xyz"[k], f.inlet_hi[k]),
                  sc.place_of(key), key);
    if (f.inlet_lo[k] < lo[k] || f.inlet_hi[k] > hi[k])
      throw Error(fmt::format("feeder '{}': the inlet [{:g}, {:g}] m along {} is not inside the container [{:g}, {:g}] m",
                              f.name, f.inlet_lo[k], f.inlet_hi[k], "xyz"[k], lo[k], hi[k]),
                  sc.place_of(key), key);
  }
}

FeederSpec read_feeder(const Scenario &sc, const toml::table &t, std::size_t i) {
  FeederSpec f;
  f.name = t["name"] ? str(t, "name") : fmt::format("feeder{}", i);
  const std::string at = fmt::format("feeder[{}]", i);
  if (t["from"].is_value() == t["species"].is_value())
    throw Error(fmt::format("feeder '{}' wants either 'from' (a particles CSV) or 'species'", f.name), sc.place_of(at), at);
  if (t["rate"].is_value() == t["mass_rate"].is_value())
    throw Error(fmt::format("feeder '{}' wants either 'rate' (grains/s) or 'mass_rate'", f.name), sc.place_of(at), at);
  if (t["from"]) {
    f.from = near_scenario(sc, str(t, "from"));
    if (std::filesystem::is_directory(f.from)) f.from = final_state_of(sc, f.from, at + ".from");
  }
  if (t["species"]) f.species = species_index(sc, str(t, "species"), at + ".species");
  f.random_order = str(t, "order") == "random";
  f.rate = opt_num(t, "rate");
  f.mass_rate = opt_num(t, "mass_rate");
  f.count = t["count"].value<std::int64_t>();
  f.start = num(t, "start");
  f.every = num(t, "every");
  f.inlet_lo = vec(t, "inlet_lo");
  f.inlet_hi = vec(t, "inlet_hi");
  f.velocity = vec(t, "velocity");
  f.velocity_spread = num(t, "velocity_spread");
  f.charge_to_mass = num(t, "charge_to_mass");
  f.charge_to_mass_spread = num(t, "charge_to_mass_spread");
  // (the resolved table has every default: the places say what the file gave)
  if (!f.from.empty() && (sc.places.count(at + ".charge_to_mass") || sc.places.count(at + ".charge_to_mass_spread"))) {
    const std::string key = at + ".charge_to_mass";
    throw Error(fmt::format("feeder '{}' takes its grains' charges from its file: charge_to_mass is for a species feeder",
                            f.name),
                sc.place_of(key), key);
  }
  check_inlet(sc, f, i);
  return f;
}

OutletSpec read_outlet(const Scenario &sc, const toml::table &t, std::size_t i) {
  OutletSpec o;
  o.name = str(t, "name");
  const std::string at = fmt::format("outlet[{}]", i);
  const int kinds = (t["below"] ? 1 : 0) + (t["above"] ? 1 : 0) + (t["lo"] || t["hi"] ? 1 : 0);
  if (kinds != 1)
    throw Error(fmt::format("outlet '{}' wants one of 'below', 'above' (a plane) or 'lo' and 'hi' (a box)", o.name),
                sc.place_of(at), at);
  o.axis = axis_of(str(t, "axis"));
  if (t["lo"] || t["hi"]) {
    if (!t["lo"] || !t["hi"])
      throw Error(fmt::format("outlet '{}': a box wants both 'lo' and 'hi'", o.name), sc.place_of(at), at);
    o.box = true;
    o.lo = vec(t, "lo");
    o.hi = vec(t, "hi");
    for (int k = 0; k < 3; ++k)
      if (!(o.lo[k] < o.hi[k])) {
        const std::string key = at + ".lo";
        throw Error(fmt::format("outlet '{}': lo.{} must be below hi.{}", o.name, "xyz"[k], "xyz"[k]), sc.place_of(key), key);
      }
  } else {
    o.below = t["below"].is_value();
    o.at = num(t, o.below ? "below" : "above");
  }
  return o;
}

BinSpec read_bin(const Scenario &sc, const toml::table &t, std::size_t i) {
  BinSpec b;
  b.name = str(t, "name");
  const std::string at = fmt::format("bin[{}]", i);
  if (t["outlet"]) {
    const std::string name = str(t, "outlet");
    const auto it = std::find_if(sc.outlets.begin(), sc.outlets.end(), [&](const OutletSpec &o) { return o.name == name; });
    if (it == sc.outlets.end())
      throw Error(fmt::format("bin '{}': no outlet named '{}'", b.name, name), sc.place_of(at + ".outlet"), at + ".outlet");
    b.outlet = static_cast<int>(it - sc.outlets.begin());
  } else if (sc.outlets.size() != 1) {
    throw Error(fmt::format("bin '{}' wants 'outlet': the scenario has {} outlets", b.name, sc.outlets.size()),
                sc.place_of(at), at);
  }
  b.axis = axis_of(str(t, "axis"));
  b.from = num(t, "from");
  b.to = num(t, "to");
  const OutletSpec &o = sc.outlets[static_cast<std::size_t>(b.outlet)];
  if (!(b.from < b.to))
    throw Error(fmt::format("bin '{}': from = {:g} m must be below to = {:g} m", b.name, b.from, b.to),
                sc.place_of(at + ".to"), at + ".to");
  if (!o.box && b.axis == o.axis)
    throw Error(fmt::format("bin '{}' lies along {}, the axis outlet '{}' is normal to", b.name, "xyz"[b.axis], o.name),
                sc.place_of(at + ".axis"), at + ".axis");
  return b;
}

// The bins of an outlet share one axis and do not overlap: each leaving point is in one bin at most.
void check_bins(const Scenario &sc) {
  for (std::size_t i = 0; i < sc.bins.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const BinSpec &a = sc.bins[j], &b = sc.bins[i];
      if (a.outlet != b.outlet) continue;
      const std::string at = fmt::format("bin[{}]", i);
      if (a.axis != b.axis)
        throw Error(fmt::format("bin '{}' lies along {}, bin '{}' of the same outlet along {}: one axis per outlet", b.name,
                                "xyz"[b.axis], a.name, "xyz"[a.axis]),
                    sc.place_of(at + ".axis"), at + ".axis");
      if (b.from < a.to && a.from < b.to)
        throw Error(fmt::format("bin '{}' [{:g}, {:g}) m overlaps bin '{}' [{:g}, {:g}) m", b.name, b.from, b.to, a.name,
                                a.from, a.to),
                    sc.place_of(at + ".from"), at + ".from");
    }
}

}  // namespace

void read_flow(Scenario &sc) {
  const toml::table &r = sc.resolved;
  each(r, "feeder", [&](const toml::table &t, std::size_t i) { sc.feeders.push_back(read_feeder(sc, t, i)); });
  each(r, "outlet", [&](const toml::table &t, std::size_t i) { sc.outlets.push_back(read_outlet(sc, t, i)); });
  each(r, "bin", [&](const toml::table &t, std::size_t i) { sc.bins.push_back(read_bin(sc, t, i)); });
  check_flow_names(sc);
  check_bins(sc);
  if (sc.open_flow() && sc.field_solver != FieldSolverKind::None)
    throw Error("feeders and outlets work with field.solver = \"none\" for now: the granules' own field is not yet "
                "refreshed as grains come and go (electrodes and field.uniform act)",
                sc.place_of("field.solver"), "field.solver");
}

}  // namespace tribo
