#include "scenario/names.hpp"

#include <fmt/format.h>

namespace tribo {
namespace {

constexpr std::size_t kMaxName = 64;
constexpr const char *kAllowed =
    "1 to 64 of the letters A-Z a-z, the digits 0-9 and _ - . +, starting with a letter or _";

// What the readers need: no comma, quote, space or newline in a CSV cell; not
// read as a species index by placement.from_csv (no leading digit).
bool safe_name(const std::string &s) {
  if (s.empty() || s.size() > kMaxName) return false;
  auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  if (!letter(s[0])) return false;
  for (char c : s)
    if (!letter(c) && !(c >= '0' && c <= '9') && c != '-' && c != '.' && c != '+') return false;
  return true;
}

template <typename List>
void check_list(const Scenario &sc, const List &items, const char *table) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string key = fmt::format("{}[{}].name", table, i);
    const std::string &name = items[i].name;
    if (!safe_name(name))
      throw Error(fmt::format("{} name \"{}\" is not allowed: a name is {}", table, brief(name, 40), kAllowed),
                  sc.place_of(key), key);
    for (std::size_t j = 0; j < i; ++j)
      if (items[j].name == name)
        throw Error(fmt::format("{} '{}' is defined twice (first as {}[{}]): the outputs could not tell them apart",
                                table, name, table, j),
                    sc.place_of(key), key);
  }
}

}  // namespace

void check_names(const Scenario &sc) {
  check_list(sc, sc.materials, "material");
  check_list(sc, sc.species, "species");
  check_list(sc, sc.walls, "wall");
  // the box's faces share series.csv's columns with the free walls, and charge_<name>_C
  // must not meet the fixed column charge_to_ground_C
  static const char *kReserved[] = {"x-", "x+", "y-", "y+", "z-", "z+", "to_ground"};
  for (std::size_t i = 0; i < sc.walls.size(); ++i)
    for (const char *face : kReserved)
      if (sc.walls[i].name == face) {
        const std::string key = fmt::format("wall[{}].name", i);
        throw Error(fmt::format("wall name '{}' is taken by {}: the series columns would repeat (the box's faces "
                                "are x-, x+, y-, y+, z-, z+)",
                                face, face[0] == 't' ? "the column charge_to_ground_C" : "a face of the box"),
                    sc.place_of(key), key);
      }
}

void check_flow_names(const Scenario &sc) {
  check_list(sc, sc.feeders, "feeder");
  check_list(sc, sc.outlets, "outlet");
  check_list(sc, sc.bins, "bin");
  // "lost" stands in departures.csv's outlet column for grains that left elsewhere
  for (std::size_t i = 0; i < sc.outlets.size(); ++i)
    if (sc.outlets[i].name == "lost") {
      const std::string key = fmt::format("outlet[{}].name", i);
      throw Error("outlet name 'lost' is taken: departures.csv names so the grains that left elsewhere", sc.place_of(key), key);
    }
}

}  // namespace tribo
