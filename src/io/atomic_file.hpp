// Files written whole or not at all: the text goes to a temporary file beside
// the target, is flushed to disk, and replaces the target by rename, so a
// crash never leaves half a file.
#pragma once
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace tribo {

void write_file_atomically(const std::filesystem::path &path, std::string_view content);
// The file is the pieces one after the other (no copy of them is made).
void write_file_atomically(const std::filesystem::path &path, std::initializer_list<std::string_view> pieces);

// The same, written piece by piece, for a file too large to hold in memory.
// Nothing throws before commit(): the first failure is kept and thrown there,
// so a writer can be fed by a collective step that every rank must finish.
// A file never committed is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile &) = delete;
  AtomicFile &operator=(const AtomicFile &) = delete;

  void write(std::string_view bytes);
  void write_at(std::size_t offset, std::string_view bytes);  // over what is already written
  void commit();  // flush to disk and replace the target
  // The same, and the target as it was becomes `<target>.prev` (by a hard link,
  // else a rename): at every moment the target or .prev is a whole file.
  void commit_keeping_previous();

 private:
  void fail(const std::string &what);
  void flush_and_close();
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
  std::optional<std::string> error_;
};

}  // namespace tribo
