// Checks a parsed TOML document against the schema and produces the resolved
// table: every value in SI, defaults filled. Errors name file:line:column.
#pragma once
#include <map>
#include <string>

#include <toml++/toml.h>

#include "core/error.hpp"

namespace tribo {

struct Validated {
  toml::table resolved;
  std::map<std::string, SourcePlace> places;  // display path -> where it was written
};

// `overridden` maps display paths set from the command line to their place.
Validated validate_scenario(const toml::table &doc, const std::string &file,
                            const std::map<std::string, SourcePlace> &overridden);

// Applies one "a.b[2].c=value" override to the document; returns its display path.
std::string apply_override(toml::table &doc, const std::string &assignment);

std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace tribo
