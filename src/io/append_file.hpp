// A text file that grows by appending (series.csv, species.csv): each append is
// one write(2) straight to the file, so a crash loses only what was not yet
// appended; sync() puts it on disk (before a checkpoint records the length).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string_view>

namespace tribo {

class AppendFile {
 public:
  AppendFile() = default;
  ~AppendFile();
  AppendFile(const AppendFile &) = delete;
  AppendFile &operator=(const AppendFile &) = delete;

  // A new file holding `head` (written atomically).
  void create(const std::filesystem::path &path, std::string_view head);
  // The file as a checkpoint left it: cut back to `length` bytes (what was appended
  // after the checkpoint goes); Error when it is shorter than that.
  void reopen(const std::filesystem::path &path, std::uint64_t length);
  void append(std::string_view text);
  void sync();
  std::uint64_t size() const { return size_; }

 private:
  void open_for_append();
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

}  // namespace tribo
