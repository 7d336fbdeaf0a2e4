// Guards on what the readers are handed, applied before any parsing: a regular
// file of bounded size (never a folder, /dev/zero or a pipe), and TOML text
// whose keys and values are not nested deeper than a scenario ever needs (the
// TOML parser recurses on each level and would run out of stack).
#pragma once
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.hpp"

namespace tribo {

inline constexpr std::uintmax_t kMaxScenarioBytes = 16u << 20;
inline constexpr int kMaxNesting = 64;

// Opens `file` for reading after checking it is a regular file of at most
// `max_bytes`; `what` names it in messages ("the scenario file").
std::ifstream open_input(const std::filesystem::path &file, std::uintmax_t max_bytes, const char *what,
                         const std::string &key = {});
// The whole of such a file.
std::string read_input(const std::filesystem::path &file, std::uintmax_t max_bytes, const char *what);

// Throws when dotted keys ("a.b.c") or brackets nest deeper than kMaxNesting;
// `name` (and the line, when `lines`: a --set value has none) go into the message.
void check_nesting(std::string_view text, const std::string &name, bool lines = true);

}  // namespace tribo
