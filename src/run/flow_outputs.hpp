// The files of a run with feeders or outlets: departures.csv (every grain that left, one row
// each, appended), bins.csv (what each product holds, its purity and recovery) and
// splitter.csv (both against a splitter's position on each outlet with bins), rewritten
// at each series row. On the root; src/flow/products.hpp has the definitions.
#pragma once
#include <filesystem>
#include <string>

#include "io/append_file.hpp"
#include "io/binary.hpp"
#include "run/simulation.hpp"

namespace tribo {

// bins.csv's text: a row per product and species
std::string bins_csv(const Scenario &sc, const Flow &flow);
// splitter.csv's text: for each outlet with bins, `points` splitter positions
std::string splitter_csv(const Scenario &sc, const Flow &flow, int points = 101);
// one departures.csv row per departure [from, to)
std::string departure_rows(const Scenario &sc, const Flow &flow, std::size_t from, std::size_t to);

// run.json's "flow": the grains fed, in the domain, collected and lost, and each product's
// purity and recovery (null where there is none)
std::string flow_json(const Scenario &sc, const Flow &flow, std::int64_t in_domain);

class FlowOutputs {
 public:
  FlowOutputs() = default;
  FlowOutputs(std::filesystem::path dir, const Simulation &sim, bool fresh);
  // The departures since the last call, and bins.csv and splitter.csv anew.
  void update(const Simulation &sim);
  void save(ByteWriter &w);
  void load(ByteReader &r);

 private:
  bool on_ = false;
  std::filesystem::path dir_;
  AppendFile departures_;
  std::uint64_t written_ = 0;  // departures in the file
};

}  // namespace tribo
