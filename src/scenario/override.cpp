// --set key=value: edits the parsed document before validation, so an
// override is checked exactly like a value written in the file.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <vector>

#include <fmt/format.h>

#include "scenario/input_file.hpp"
#include "scenario/validate.hpp"

namespace tribo {
namespace {

constexpr long kMaxIndex = 1000000000;  // more than any list of a scenario holds

struct Segment {
  std::string key;   // empty when this segment is only an index
  long index = -1;   // -1: none
};

// An index as written ("3"), or a message when it is none or past any list.
long index_of(const std::string &digits, const std::string &shown) {
  long i = -1;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), i);
  if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() || i > kMaxIndex)
    throw Error(fmt::format("{}: index '{}' is not one of a list's (0 to {})", shown, brief(digits), kMaxIndex));
  return i;
}

std::vector<Segment> split_path(const std::string &path, const std::string &shown) {
  std::vector<Segment> out;
  std::size_t start = 0;
  while (start <= path.size()) {
    const auto dot = path.find('.', start);
    std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw Error(fmt::format("{}: empty part in the key", shown));
    auto digits = [](const std::string &t) {
      return std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c); });
    };
    if (digits(part)) {
      out.push_back({"", index_of(part, shown)});
    } else if (auto br = part.find('['); br != std::string::npos && part.back() == ']') {
      out.push_back({part.substr(0, br), -1});
      const std::string idx = part.substr(br + 1, part.size() - br - 2);
      if (idx.empty() || !digits(idx)) throw Error(fmt::format("{}: bad index '[{}]'", shown, brief(idx)));
      out.push_back({"", index_of(idx, shown)});
    } else {
      out.push_back({part, -1});
    }
    if (out.size() > kMaxNesting) throw Error(fmt::format("{}: the key has more than {} parts", shown, kMaxNesting));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return out;
}

}  // namespace

std::string apply_override(toml::table &doc, const std::string &assignment) {
  // messages name the argument, shortened: it may be anything the shell passed
  const std::string shown = fmt::format("--set {}", brief(assignment));
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(fmt::format("{}: wants key=value, as in simulation.duration=\"0.5 s\"", shown));
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  check_nesting(text, shown, false);
  // The value is TOML ("0.5", "[1, 2, 3]", "true", "\"3 mm\""); anything else is a string.
  toml::table holder;
  try {
    holder = toml::parse(fmt::format("v = {}", text));
  } catch (const toml::parse_error &) {
    holder.insert("v", text);
  }
  toml::node *value = holder.get("v");

  const auto segments = split_path(path, shown);
  toml::node *at = &doc;
  std::string display;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const Segment &seg = segments[s];
    const bool last = s + 1 == segments.size();
    if (seg.index >= 0) {
      auto *arr = at->as_array();
      if (!arr || seg.index >= static_cast<long>(arr->size()))
        throw Error(fmt::format("{}: '{}' has no entry {}", shown, brief(display), seg.index));
      display += fmt::format("[{}]", seg.index);
      at = arr->get(static_cast<std::size_t>(seg.index));
      if (last) {
        value->visit([&](auto &&x) { arr->replace(arr->begin() + seg.index, std::move(x)); });
        return display;
      }
      continue;
    }
    auto *tbl = at->as_table();
    if (!tbl) throw Error(fmt::format("{}: '{}' is not a table", shown, brief(display)));
    display = display.empty() ? seg.key : display + "." + seg.key;
    if (last) {
      value->visit([&](auto &&x) { tbl->insert_or_assign(seg.key, std::move(x)); });
      return display;
    }
    if (!tbl->contains(seg.key)) tbl->insert(seg.key, toml::table{});
    at = tbl->get(seg.key);
  }
  return display;
}

}  // namespace tribo
