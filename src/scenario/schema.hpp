// The scenario schema: one table of every key a scenario may hold, with its
// type, dimension, range, default and help. Validation, docs/scenario.md
// (`tribodem schema`) and the resolved scenario all come from this table.
#pragma once
#include <span>
#include <string_view>

namespace tribo {

enum class KeyType {
  Quantity,      // a number with a dimension: SI number or "3 mm"
  Integer,
  Boolean,
  Choice,        // one of the '|'-separated words in `choices`
  String,
  Vector,        // three quantities of one dimension
  Strings,       // a list of strings
  Distribution,  // a quantity, or { distribution = "...", mean, std, min, max }
  Waveform,      // a voltage, or { waveform = "constant|sine|ramp", offset, amplitude, frequency, phase, rate }
  TableArray,    // [[name]]: each entry's keys are listed as name[].key
};

struct KeySpec {
  std::string_view path;       // "simulation.dt", "material[].density"
  KeyType type;
  std::string_view dimension;  // for Quantity/Vector/Distribution: a name from units.hpp
  std::string_view fallback;   // TOML text of the default; "" means no default
  bool required;
  double min, max;             // allowed range (SI), inclusive
  std::string_view choices;    // for Choice
  std::string_view help;
};

std::span<const KeySpec> scenario_schema();
const KeySpec *find_key(std::string_view path);  // path with [] for array entries

}  // namespace tribo
