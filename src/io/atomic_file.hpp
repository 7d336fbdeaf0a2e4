// Files written whole or not at all: the text goes to a temporary file beside
// the target, is flushed to disk, and replaces the target by rename, so a
// crash never leaves half a file.
#pragma once
#include <filesystem>
#include <string_view>

namespace tribo {

void write_file_atomically(const std::filesystem::path &path, std::string_view content);

}  // namespace tribo
