// Quantities with units in scenario files: "3 mm", "2.4 GPa", "9.81 m/s^2".
// A value is parsed into an SI number and a dimension (exponents of m, kg, s, A)
// that the schema checks against the dimension a key wants.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace tribo {

struct Dimension {
  std::array<int, 4> e{};  // exponents of m, kg, s, A
  friend bool operator==(const Dimension &, const Dimension &) = default;
};

// The dimensions the schema uses, by name ("length", "frequency", ...).
struct NamedDimension {
  std::string_view name;     // "a length"
  std::string_view example;  // "3 mm"
  Dimension dim;
};
const NamedDimension &dimension_named(std::string_view kind);  // throws std::out_of_range
std::string describe_dimension(const Dimension &d);           // "a length", or "m^2 kg s^-1"

struct Quantity {
  double value = 0;  // SI
  Dimension dim;
};

// Parses "<number> [unit expression]". Returns nothing and fills why on failure.
std::optional<Quantity> parse_quantity(std::string_view text, std::string *why);

}  // namespace tribo
