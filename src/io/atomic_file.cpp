#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include "core/error.hpp"

namespace tribo {

void write_file_atomically(const std::filesystem::path &path, std::string_view content) {
  write_file_atomically(path, {content});
}

void write_file_atomically(const std::filesystem::path &path, std::initializer_list<std::string_view> pieces) {
  AtomicFile file(path);
  for (std::string_view content : pieces) file.write(content);
  file.commit();
}

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)), tmp_(path_.string() + ".tmp") {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) error_ = fmt::format("cannot write '{}': {}", tmp_.string(), std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (fd_ >= 0 || error_) ::unlink(tmp_.c_str());
}

void AtomicFile::fail(const std::string &what) {
  if (!error_) error_ = fmt::format("cannot {} '{}': {}", what, path_.string(), std::strerror(errno));
}

void AtomicFile::write(std::string_view bytes) {
  std::size_t done = 0;
  while (!error_ && done < bytes.size()) {
    const ssize_t w = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (w == 0) errno = EIO;  // (a full device can answer 0: not a reason to spin)
    if ((w < 0 && errno != EINTR) || w == 0) fail("write");
    if (w > 0) done += static_cast<std::size_t>(w);
  }
}

void AtomicFile::write_at(std::size_t offset, std::string_view bytes) {
  std::size_t done = 0;
  while (!error_ && done < bytes.size()) {
    const ssize_t w = ::pwrite(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(offset + done));
    if (w == 0) errno = EIO;
    if ((w < 0 && errno != EINTR) || w == 0) fail("write");
    if (w > 0) done += static_cast<std::size_t>(w);
  }
}

void AtomicFile::flush_and_close() {
  if (!error_ && ::fsync(fd_) != 0) fail("write");
  if (fd_ >= 0 && ::close(fd_) != 0) fail("write");
  fd_ = -1;
}

void AtomicFile::commit() {
  flush_and_close();
  if (!error_ && std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("replace");
  if (error_) throw Error(*error_);  // the destructor removes the temporary file
  error_.reset();
}

void AtomicFile::commit_keeping_previous() {
  flush_and_close();
  const std::string prev = path_.string() + ".prev", link_tmp = prev + ".tmp";
  if (!error_ && ::access(path_.c_str(), F_OK) == 0) {
    ::unlink(link_tmp.c_str());
    // a second name for the old file, moved over .prev in one step; where the file
    // system has no hard links the old file moves there itself (then for a moment
    // only .prev and the new temporary file exist, both whole)
    if (::link(path_.c_str(), link_tmp.c_str()) == 0) {
      if (std::rename(link_tmp.c_str(), prev.c_str()) != 0) fail("keep the previous");
    } else if (std::rename(path_.c_str(), prev.c_str()) != 0) {
      fail("keep the previous");
    }
  }
  if (!error_ && std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("replace");
  if (error_) throw Error(*error_);
  error_.reset();
}

}  // namespace tribo
