// Reading the resolved scenario table (validated, SI, defaults filled): the values are
// there and of their type, so each read is one line.
#pragma once
#include <optional>
#include <string>

#include <toml++/toml.h>

#include "core/vec3.hpp"

namespace tribo::resolved {

inline double num(const toml::table &t, const char *k) { return t[k].value<double>().value(); }
inline std::optional<double> opt_num(const toml::table &t, const char *k) { return t[k].value<double>(); }
inline std::string str(const toml::table &t, const char *k) { return t[k].value<std::string>().value_or(""); }
inline const toml::table &sub(const toml::table &t, const char *k) { return *t[k].as_table(); }
inline Vec3 vec(const toml::table &t, const char *k) {
  const auto &a = *t[k].as_array();
  return {a[0].value<double>().value(), a[1].value<double>().value(), a[2].value<double>().value()};
}
// fn(table, index) for each table of the array `k` (none when absent)
template <typename F>
void each(const toml::table &t, const char *k, F &&f) {
  if (const auto *arr = t[k].as_array())
    for (std::size_t i = 0; i < arr->size(); ++i) f(*arr->get(i)->as_table(), i);
}

}  // namespace tribo::resolved
