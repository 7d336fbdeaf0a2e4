#include "scenario/units.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace tribo {
namespace {

constexpr Dimension D(int m, int kg, int s, int a) { return Dimension{{m, kg, s, a}}; }

struct UnitDef {
  std::string_view symbol;
  double factor;  // SI value of one unit
  Dimension dim;
  bool prefixable;
};

// Symbols that take SI prefixes are marked; whole symbols are matched first so
// that "min", "Pa" or "eV" are never read as prefix + unit.
const UnitDef kUnits[] = {
    {"m", 1.0, D(1, 0, 0, 0), true},
    {"g", 1e-3, D(0, 1, 0, 0), true},
    {"s", 1.0, D(0, 0, 1, 0), true},
    {"min", 60.0, D(0, 0, 1, 0), false},
    {"h", 3600.0, D(0, 0, 1, 0), false},
    {"Hz", 1.0, D(0, 0, -1, 0), true},
    {"N", 1.0, D(1, 1, -2, 0), true},
    {"Pa", 1.0, D(-1, 1, -2, 0), true},
    {"J", 1.0, D(2, 1, -2, 0), true},
    {"eV", 1.602176634e-19, D(2, 1, -2, 0), true},
    {"W", 1.0, D(2, 1, -3, 0), true},
    {"C", 1.0, D(0, 0, 1, 1), true},
    {"A", 1.0, D(0, 0, 0, 1), true},
    {"V", 1.0, D(2, 1, -3, -1), true},
    {"F", 1.0, D(-2, -1, 4, 2), true},
    {"rad", 1.0, D(0, 0, 0, 0), false},
    {"deg", std::numbers::pi / 180.0, D(0, 0, 0, 0), false},
    {"rpm", 1.0 / 60.0, D(0, 0, -1, 0), false},
};

struct Prefix {
  std::string_view symbol;
  double factor;
};
const Prefix kPrefixes[] = {{"p", 1e-12}, {"n", 1e-9}, {"u", 1e-6}, {"\xc2\xb5", 1e-6},
                            {"m", 1e-3},  {"c", 1e-2}, {"k", 1e3},  {"M", 1e6},
                            {"G", 1e9}};

const NamedDimension kNamed[] = {
    {"dimensionless", "0.5", D(0, 0, 0, 0)},
    {"length", "3 mm", D(1, 0, 0, 0)},
    {"mass", "16 g", D(0, 1, 0, 0)},
    {"time", "1 us", D(0, 0, 1, 0)},
    {"frequency", "50 Hz", D(0, 0, -1, 0)},
    {"velocity", "0.3 m/s", D(1, 0, -1, 0)},
    {"acceleration", "9.81 m/s^2", D(1, 0, -2, 0)},
    {"density", "1140 kg/m^3", D(-3, 1, 0, 0)},
    {"pressure", "2.4 GPa", D(-1, 1, -2, 0)},
    {"energy", "4.3 eV", D(2, 1, -2, 0)},
    {"charge", "1 pC", D(0, 0, 1, 1)},
    {"voltage", "10 kV", D(2, 1, -3, -1)},
    {"electric field", "3 MV/m", D(1, 1, -3, -1)},
    {"stiffness", "1000 N/m", D(0, 1, -2, 0)},
    {"viscosity", "18 uPa s", D(-1, 1, -1, 0)},
    {"mass flow", "5 g/s", D(0, 1, -1, 0)},
    {"charge per mass", "5 nC/g", D(0, -1, 1, 1)},
    {"angle", "90 deg", D(0, 0, 0, 0)},
};

bool match_symbol(std::string_view sym, double &factor, Dimension &dim) {
  for (const auto &u : kUnits)
    if (u.symbol == sym) { factor = u.factor; dim = u.dim; return true; }
  for (const auto &p : kPrefixes) {
    if (sym.size() <= p.symbol.size() || sym.substr(0, p.symbol.size()) != p.symbol) continue;
    const auto rest = sym.substr(p.symbol.size());
    for (const auto &u : kUnits)
      if (u.prefixable && u.symbol == rest) { factor = p.factor * u.factor; dim = u.dim; return true; }
  }
  return false;
}

bool is_symbol_char(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || static_cast<unsigned char>(c) >= 0x80;
}

}  // namespace

const NamedDimension &dimension_named(std::string_view kind) {
  for (const auto &n : kNamed)
    if (n.name == kind) return n;
  throw std::out_of_range(fmt::format("unknown dimension '{}'", kind));
}

std::string describe_dimension(const Dimension &d) {
  for (const auto &n : kNamed)
    if (n.dim == d && n.name != "angle") {
      if (n.name == "dimensionless") return "a plain number";
      const bool vowel = std::string_view("aeiou").find(n.name[0]) != std::string_view::npos;
      return fmt::format("{} {}", vowel ? "an" : "a", n.name);
    }
  static const char *base[] = {"m", "kg", "s", "A"};
  std::string out;
  for (int k = 0; k < 4; ++k)
    if (d.e[k] != 0) out += fmt::format("{}{}^{}", out.empty() ? "" : " ", base[k], d.e[k]);
  return out;
}

std::optional<Quantity> parse_quantity(std::string_view text, std::string *why) {
  auto fail = [&](std::string msg) -> std::optional<Quantity> {
    if (why) *why = std::move(msg);
    return std::nullopt;
  };
  std::size_t pos = 0;
  auto skip_space = [&] {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
  };
  skip_space();
  // strtod needs a terminated buffer; a quantity string is short.
  const std::string buf(text.substr(pos));
  char *end = nullptr;
  const double number = std::strtod(buf.c_str(), &end);
  if (end == buf.c_str()) return fail("it does not start with a number");
  if (!std::isfinite(number)) return fail("the number is not finite");
  pos += static_cast<std::size_t>(end - buf.c_str());

  Quantity q{number, {}};
  bool denominator = false;
  bool first = true;
  for (;;) {
    skip_space();
    if (pos >= text.size()) break;
    if (text[pos] == '/') {
      if (denominator) return fail("only one '/' is allowed in a unit");
      denominator = true;
      ++pos;
      skip_space();
    } else if (text[pos] == '*') {
      ++pos;
      skip_space();
    } else if (!first && !is_symbol_char(text[pos])) {
      return fail(fmt::format("unexpected '{}' in the unit", text[pos]));
    }
    const std::size_t start = pos;
    while (pos < text.size() && is_symbol_char(text[pos])) ++pos;
    const std::string_view sym = text.substr(start, pos - start);
    if (sym.empty()) return fail("a unit symbol is missing");
    double factor = 1;
    Dimension dim;
    if (!match_symbol(sym, factor, dim)) return fail(fmt::format("unknown unit '{}'", sym));
    int power = 1;
    if (pos < text.size() && text[pos] == '^') {
      ++pos;
      const std::size_t pstart = pos;
      if (pos < text.size() && (text[pos] == '-' || text[pos] == '+')) ++pos;
      while (pos < text.size() && std::isdigit(static_cast<unsigned char>(text[pos]))) ++pos;
      const auto digits = text.substr(pstart, pos - pstart);
      auto [p, ec] = std::from_chars(digits.data() + (digits[0] == '+' ? 1 : 0),
                                     digits.data() + digits.size(), power);
      if (ec != std::errc() || p != digits.data() + digits.size() || power < -8 || power > 8)
        return fail("a unit power must be a small integer, as in m/s^2");
    }
    if (denominator) power = -power;
    q.value *= std::pow(factor, power);
    for (int k = 0; k < 4; ++k) q.dim.e[k] += dim.e[k] * power;
    first = false;
  }
  if (!std::isfinite(q.value)) return fail("the value overflows");
  return q;
}

}  // namespace tribo
