#include "io/checkpoint.hpp"

#include <fstream>

#include <fmt/format.h>

#include "io/atomic_file.hpp"

namespace tribo {

namespace {
const char kMagic[8] = {'T', 'R', 'I', 'B', 'O', 'C', 'K', 'P'};

std::string_view view(const std::vector<unsigned char> &b) {
  return {reinterpret_cast<const char *>(b.data()), b.size()};
}
}  // namespace

CheckpointFile::CheckpointFile(const std::filesystem::path &file) : file_(file) {
  ByteWriter head;
  for (char c : kMagic) head.value(c);
  head.value(kCheckpointFormat);
  head.string(TRIBODEM_VERSION);
  size_at_ = head.bytes().size();
  head.value<std::uint64_t>(0);  // size and checksum, filled in at finish()
  head.value<std::uint64_t>(0);
  file_.write(view(head.bytes()));
}

void CheckpointFile::write(const unsigned char *data, std::size_t n) {
  file_.write({reinterpret_cast<const char *>(data), n});
}

void CheckpointFile::finish() {
  payload_.flush();
  ByteWriter sums;
  sums.value<std::uint64_t>(payload_.size());
  sums.value(payload_.checksum());
  file_.write_at(size_at_, view(sums.bytes()));
  // the last good checkpoint becomes .prev by link and rename, never by a copy a kill could cut short
  file_.commit_keeping_previous();
}

namespace {
// The whole file, read up to its size as found: a folder, a device or a FIFO is refused
// (/dev/zero would be read until memory runs out).
std::vector<unsigned char> read_regular_file(const std::filesystem::path &file) {
  std::error_code ec;
  const auto st = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(st))
    throw Error("cannot open the checkpoint: no such file", SourcePlace{file.string()});
  if (std::filesystem::is_directory(st))
    throw Error("the checkpoint is a folder, not a checkpoint file", SourcePlace{file.string()});
  if (!std::filesystem::is_regular_file(st))
    throw Error("the checkpoint is not a regular file (a device, a FIFO or a socket)", SourcePlace{file.string()});
  std::ifstream in(file, std::ios::binary);
  const auto size = std::filesystem::file_size(file, ec);
  if (!in || ec) throw Error("cannot open the checkpoint", SourcePlace{file.string()});
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char *>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));  // (shorter if it shrank meanwhile: the checks below catch it)
  return bytes;
}
}  // namespace

std::vector<unsigned char> read_checkpoint(const std::filesystem::path &file) {
  const std::vector<unsigned char> bytes = read_regular_file(file);
  const std::string what = fmt::format("checkpoint '{}'", file.string());
  ByteReader r(bytes.data(), bytes.size(), what);
  for (char c : kMagic)
    if (r.value<char>() != c) throw Error(what + " is not a tribodem checkpoint");
  const auto format = r.value<std::uint32_t>();
  if (format != kCheckpointFormat)
    throw Error(fmt::format("{} has format {}, this tribodem reads format {}", what, format, kCheckpointFormat));
  const std::string version = r.string();
  if (version != TRIBODEM_VERSION)
    throw Error(fmt::format("{} was written by tribodem {}; this is {}: resume it with that version", what, version,
                            TRIBODEM_VERSION));
  const auto size = r.value<std::uint64_t>();
  const auto sum = r.value<std::uint64_t>();
  const std::size_t header = bytes.size() - static_cast<std::size_t>(std::min<std::uint64_t>(size, bytes.size()));
  if (size > bytes.size() || header != 8 + 4 + 8 + version.size() + 8 + 8)
    throw Error(what + " is truncated or damaged (its length does not match)");
  if (fnv1a(bytes.data() + header, static_cast<std::size_t>(size)) != sum)
    throw Error(what + " is damaged (its checksum does not match)");
  return {bytes.begin() + static_cast<std::ptrdiff_t>(header), bytes.end()};
}

}  // namespace tribo
