// The resolved scenario's text: toml++'s, with every float rewritten in the
// shortest form that round-trips (fmt's "{}"), so that it reads as it was written.
#include <cctype>
#include <charconv>
#include <sstream>

#include <fmt/format.h>

#include "scenario/scenario.hpp"

namespace tribo {
namespace {

bool token_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '+' || c == '-' || c == ':';
}

// A float token (digits with '.' or an exponent) in the shortest form; anything else as it is.
std::string shortest(const std::string &token) {
  if (token.find_first_of(".eE") == std::string::npos || token.find_first_of(":_xob") != std::string::npos)
    return token;
  double v = 0;
  const char *b = token.data() + (token[0] == '+' ? 1 : 0), *e = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e) return token;
  std::string out = fmt::format("{}", v);
  if (out.find_first_of(".eEni") == std::string::npos) out += ".0";  // still a float, not an integer
  return out;
}

// The length of the string that opens at text[i] (a quote), to past its closing quote.
std::size_t string_end(const std::string &text, std::size_t i) {
  const char q = text[i];
  const bool triple = text.compare(i, 3, std::string(3, q)) == 0;
  std::size_t k = i + (triple ? 3 : 1);
  while (k < text.size()) {
    if (q == '"' && text[k] == '\\') { k += 2; continue; }
    if (triple ? text.compare(k, 3, std::string(3, q)) == 0 : text[k] == q) return k + (triple ? 3 : 1);
    if (!triple && text[k] == '\n') return k;
    ++k;
  }
  return k;
}

}  // namespace

std::string resolved_toml(const Scenario &sc) {
  std::ostringstream s;
  s << sc.resolved;
  const std::string text = s.str();
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '"' || c == '\'') {
      const std::size_t e = string_end(text, i);
      out.append(text, i, e - i);
      i = e;
    } else if (c == '#') {
      const std::size_t e = std::min(text.find('\n', i), text.size());
      out.append(text, i, e - i);
      i = e;
    } else if (token_char(c) && (i == 0 || !token_char(text[i - 1]))) {
      std::size_t e = i;
      while (e < text.size() && token_char(text[e])) ++e;
      const std::string token = text.substr(i, e - i);
      const bool number = std::isdigit(static_cast<unsigned char>(c)) ||
                          ((c == '+' || c == '-') && token.size() > 1 && std::isdigit(static_cast<unsigned char>(token[1])));
      out += number ? shortest(token) : token;
      i = e;
    } else {
      out += c;
      ++i;
    }
  }
  return out;
}

}  // namespace tribo
