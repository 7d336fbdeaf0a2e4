// Files written whole or not at all: the text goes to a temporary file beside
// the target, is flushed to disk, and replaces the target by rename, so a
// crash never leaves half a file.
#pragma once
#include <filesystem>
#include <initializer_list>
#include <string_view>

namespace tribo {

void write_file_atomically(const std::filesystem::path &path, std::string_view content);
// The file is the pieces one after the other (no copy of them is made).
void write_file_atomically(const std::filesystem::path &path, std::initializer_list<std::string_view> pieces);

}  // namespace tribo
