#include "scenario/input_file.hpp"

#include <sstream>
#include <system_error>

#include <fmt/format.h>

namespace tribo {

std::ifstream open_input(const std::filesystem::path &file, std::uintmax_t max_bytes, const char *what,
                         const std::string &key) {
  const SourcePlace at{file.string()};
  std::error_code ec;
  const auto st = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(st)) throw Error(fmt::format("cannot open {}: no such file", what), at, key);
  if (std::filesystem::is_directory(st))
    throw Error(fmt::format("{} is a folder; give the file itself", what), at, key);
  if (!std::filesystem::is_regular_file(st))
    throw Error(fmt::format("{} is not a regular file (a device, a pipe or a socket cannot be read to its end)", what),
                at, key);
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) throw Error(fmt::format("cannot read the size of {}: {}", what, ec.message()), at, key);
  if (size > max_bytes)
    throw Error(fmt::format("{} holds {} bytes, more than the {} MiB it may hold", what, size, max_bytes >> 20), at, key);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot open {}", what), at, key);
  return in;
}

std::string read_input(const std::filesystem::path &file, std::uintmax_t max_bytes, const char *what) {
  std::ifstream in = open_input(file, max_bytes, what);
  std::ostringstream text;
  text << in.rdbuf();
  std::string out = std::move(text).str();
  // the size was checked before opening; a file that grew since is cut off, not read on
  if (out.size() > max_bytes)
    throw Error(fmt::format("{} grew past {} MiB while it was read", what, max_bytes >> 20), SourcePlace{file.string()});
  return out;
}

void check_nesting(std::string_view text, const std::string &name, bool lines) {
  int line = 1, depth = 0, dots = 0;
  bool piece = false;  // the last thing outside blanks was a key part or a number
  auto fail = [&](const char *what) {
    throw Error(fmt::format("{} nested more than {} levels deep; no scenario needs that", what, kMaxNesting),
                SourcePlace{name, lines ? line : 0, 0});
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      dots = 0;
      piece = false;
    } else if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      // a string: skipped whole (a multi-line one may hold newlines, counted)
      const bool multi = text.substr(i, 3) == std::string_view(c == '"' ? "\"\"\"" : "'''");
      const std::size_t open = multi ? 3 : 1;
      std::size_t j = i + open;
      while (j < text.size()) {
        if (c == '"' && text[j] == '\\') { j += 2; continue; }
        if (text[j] == c && (!multi || text.substr(j, 3) == text.substr(i, 3))) break;
        if (text[j] == '\n') {
          if (!multi) break;  // an unterminated string: the parser says so
          ++line;
        }
        ++j;
      }
      i = std::min(text.size(), j + (multi ? 3 : 1)) - 1;
      piece = true;
    } else if (c == '.') {
      if (piece && ++dots > kMaxNesting) fail("a dotted key is");
      piece = false;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) fail("brackets are");
      dots = 0;
      piece = false;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
      dots = 0;
      piece = false;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      // blanks may surround the dots of a key
    } else if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
               c == '+') {
      piece = true;
    } else {
      dots = 0;
      piece = false;
    }
  }
}

}  // namespace tribo
