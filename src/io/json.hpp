// Strict JSON for the files a run writes (run.json): strings escaped, and a number
// that is not finite (NaN, infinity) written as null, which every JSON reader takes.
#pragma once
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace tribo {

// A double for fmt that prints as null when it is not finite: fmt::format("{:.6g}", JsonNumber{x}).
struct JsonNumber {
  double value;
};

inline std::string json_string(const std::string &s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { out += '\\'; out += c; }
    else if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", static_cast<int>(c));
    else out += c;
  }
  return out + "\"";
}

}  // namespace tribo

template <>
struct fmt::formatter<tribo::JsonNumber> : fmt::formatter<double> {
  template <typename Context>
  auto format(const tribo::JsonNumber &n, Context &ctx) const {
    if (!std::isfinite(n.value)) return fmt::format_to(ctx.out(), "null");
    return fmt::formatter<double>::format(n.value, ctx);
  }
};
