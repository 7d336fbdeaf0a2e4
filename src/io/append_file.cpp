#include "io/append_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace tribo {

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::open_for_append() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw Error(fmt::format("cannot write '{}': {}", path_.string(), std::strerror(errno)));
}

void AppendFile::create(const std::filesystem::path &path, std::string_view head) {
  path_ = path;
  write_file_atomically(path_, head);
  size_ = head.size();
  open_for_append();
}

void AppendFile::reopen(const std::filesystem::path &path, std::uint64_t length) {
  path_ = path;
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    throw Error(fmt::format("cannot resume: '{}' is missing ({})", path_.string(), std::strerror(errno)));
  if (static_cast<std::uint64_t>(st.st_size) < length)
    throw Error(fmt::format("cannot resume: '{}' holds {} bytes, fewer than the {} the checkpoint wrote (was it cut "
                            "or edited?)",
                            path_.string(), st.st_size, length));
  // the rows after the checkpoint are written again as the run goes on, bit for bit
  if (::truncate(path_.c_str(), static_cast<off_t>(length)) != 0)
    throw Error(fmt::format("cannot cut '{}' back to the checkpoint: {}", path_.string(), std::strerror(errno)));
  size_ = length;
  open_for_append();
}

void AppendFile::append(std::string_view text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd_, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw Error(fmt::format("cannot write '{}': {}", path_.string(), w == 0 ? "no space" : std::strerror(errno)));
    done += static_cast<std::size_t>(w);
  }
  size_ += text.size();
}

void AppendFile::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0)
    throw Error(fmt::format("cannot write '{}': {}", path_.string(), std::strerror(errno)));
}

}  // namespace tribo
