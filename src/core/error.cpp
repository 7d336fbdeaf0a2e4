#include "core/error.hpp"

#include <fmt/format.h>

namespace tribo {

std::string SourcePlace::str() const {
  if (file.empty()) return {};
  if (line <= 0) return file;
  if (column <= 0) return fmt::format("{}:{}", file, line);
  return fmt::format("{}:{}:{}", file, line, column);
}

static std::string compose(const std::string &message, const SourcePlace &place) {
  const std::string where = place.str();
  return where.empty() ? message : where + ": " + message;
}

std::string brief(std::string_view text, std::size_t max) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    out += c >= 0x20 && c != 0x7f ? std::string(1, text[i]) : fmt::format("\\x{:02x}", c);
  }
  return text.size() > max ? out + "..." : out;
}

Error::Error(const std::string &message, SourcePlace place, std::string key)
    : std::runtime_error(compose(message, place)),
      place_(std::move(place)),
      key_(std::move(key)),
      message_(message) {}

}  // namespace tribo
