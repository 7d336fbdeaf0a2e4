// Scenarios from Python: from a TOML file or a dict, with the command line's --set overrides,
// through the same parsing and validation as `tribodem run` (scenario/load.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "run/runner.hpp"
#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

namespace tribo::py {
namespace {

toml::table to_table(const pyb::dict &d, const std::string &name, const std::string &path);
toml::array to_array(const pyb::sequence &s, const std::string &name, const std::string &path);

[[noreturn]] void not_toml(pyb::handle o, const std::string &name, const std::string &path) {
  const std::string type = pyb::str(pyb::type::handle_of(o).attr("__name__"));
  throw Error(fmt::format("'{}': a {} is not a scenario value (bool, int, float, str, list or dict)", path, type),
              SourcePlace{name}, path);
}

// One Python value as TOML, handed to put(value).
template <typename Put>
void to_node(pyb::handle o, const std::string &name, const std::string &path, Put &&put) {
  if (pyb::isinstance<pyb::bool_>(o)) put(o.cast<bool>());
  else if (pyb::isinstance<pyb::str>(o)) put(o.cast<std::string>());
  else if (pyb::isinstance<pyb::dict>(o)) put(to_table(o.cast<pyb::dict>(), name, path));
  else if (pyb::isinstance<pyb::list>(o) || pyb::isinstance<pyb::tuple>(o)) put(to_array(o.cast<pyb::sequence>(), name, path));
  else if (pyb::hasattr(o, "__index__")) put(pyb::int_(pyb::reinterpret_borrow<pyb::object>(o)).cast<std::int64_t>());  // int, numpy's
  else if (pyb::hasattr(o, "__float__")) put(pyb::float_(pyb::reinterpret_borrow<pyb::object>(o)).cast<double>());
  else not_toml(o, name, path);
}

toml::table to_table(const pyb::dict &d, const std::string &name, const std::string &path) {
  toml::table t;
  for (const auto &[k, v] : d) {
    if (!pyb::isinstance<pyb::str>(k)) not_toml(k, name, path.empty() ? "(a key)" : path + ".(a key)");
    const std::string key = k.cast<std::string>();
    const std::string at = path.empty() ? key : path + "." + key;
    to_node(v, name, at, [&](auto &&value) { t.insert_or_assign(key, std::move(value)); });
  }
  return t;
}

toml::array to_array(const pyb::sequence &s, const std::string &name, const std::string &path) {
  toml::array a;
  for (std::size_t i = 0; i < s.size(); ++i)
    to_node(s[i], name, fmt::format("{}[{}]", path, i), [&](auto &&value) { a.push_back(std::move(value)); });
  return a;
}

Scenario from_dict(const pyb::dict &d, const std::vector<std::string> &overrides, const std::string &name) {
  toml::table doc = to_table(d, name, "");
  pyb::gil_scoped_release unlocked;
  return parse_scenario(std::move(doc), name, overrides);
}

Scenario from_file(const std::filesystem::path &file, const std::vector<std::string> &overrides) {
  pyb::gil_scoped_release unlocked;
  return load_scenario(file, overrides);
}

// What `tribodem check` does past the scenario: the particles placed (a bed that does not fit fails).
std::int64_t check(const Scenario &sc) {
  pyb::gil_scoped_release unlocked;
  const Simulation sim(sc);
  return static_cast<std::int64_t>(sim.particles().size());
}

}  // namespace

void bind_scenario(pyb::module_ &m) {
  pyb::class_<Scenario>(m, "Scenario", "A validated scenario, every key in SI units with the defaults filled.")
      .def_readonly("source_file", &Scenario::source_file, "The file it was read from (or the name given to a dict).")
      .def_readonly("duration", &Scenario::duration, "simulation.duration (s)")
      .def_readonly("steps", &Scenario::steps, "simulation.steps, or None")
      .def_readonly("seed", &Scenario::seed)
      .def_property_readonly("resolved_toml", [](const Scenario &sc) { return resolved_toml(sc); },
                             "Every key as TOML, SI units, defaults filled (scenario.resolved.toml of a run).")
      .def("describe", &describe_setup, "The derived quantities and warnings, as `tribodem check` prints them.")
      .def("__repr__", [](const Scenario &sc) { return fmt::format("<tribodem.Scenario from '{}'>", sc.source_file); });
  m.def("_load_file", &from_file, pyb::arg("file"), pyb::arg("overrides") = std::vector<std::string>{});
  m.def("_load_dict", &from_dict, pyb::arg("doc"), pyb::arg("overrides") = std::vector<std::string>{},
        pyb::arg("name") = "<dict>");
  m.def("check", &check, pyb::arg("scenario"),
        "Places the particles as `tribodem check` does (raises Error when the bed does not fit); returns their count.");
}

}  // namespace tribo::py
