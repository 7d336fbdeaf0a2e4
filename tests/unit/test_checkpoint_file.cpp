// The streamed checkpoint writer: what it writes, read back, is what was put in,
// across its chunk boundaries; a failed or unfinished write leaves the last good file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include <sys/stat.h>
#include <unistd.h>

#include "core/error.hpp"
#include "io/checkpoint.hpp"

namespace tribo {
namespace {

// A folder of this process's own (two suites run at once, from two checkouts, must not
// share one), removed when the test ends: its checkpoints are some MB each.
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string &name)
      : path(std::filesystem::temp_directory_path() /
             ("tribodem_checkpoint_test_" + std::to_string(getpid()) + "_" + name)) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// The payload: small values around arrays larger than a chunk, so that both the
// buffered and the pass-through paths and their order are exercised.
void fill(ByteWriter &w, const std::vector<double> &big, const std::vector<int> &mid) {
  w.string("scenario text");
  w.value(true);
  w.vector(big);
  w.value<std::uint32_t>(7);
  for (int k = 0; k < 100000; ++k) w.value(k);  // 400 kB a value at a time, past one chunk with big
  w.vector(mid);
  w.vector_prefix(big, 10);
}

TEST(CheckpointFile, StreamedPayloadEqualsTheInMemoryOneAndReadsBack) {
  const ScratchDir scratch("stream");
  const auto dir = scratch.path;
  std::vector<double> big(1500000);  // 12 MB: three chunks
  std::iota(big.begin(), big.end(), 0.25);
  std::vector<int> mid(300000, -3);
  ByteWriter memory;
  fill(memory, big, mid);
  {
    CheckpointFile f(dir / "checkpoint.bin");
    fill(f.payload(), big, mid);
    EXPECT_EQ(f.payload().size(), memory.bytes().size());
    EXPECT_EQ(f.payload().checksum(), fnv1a(memory.bytes().data(), memory.bytes().size()));
    f.finish();
  }
  EXPECT_EQ(read_checkpoint(dir / "checkpoint.bin"), memory.bytes());
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoint.bin.tmp"));
}

TEST(CheckpointFile, UnfinishedWriteLeavesTheLastGoodFile) {
  const ScratchDir scratch("unfinished");
  const auto dir = scratch.path;
  std::vector<double> a(10, 1.0), b(2000000, 2.0);
  {
    CheckpointFile f(dir / "checkpoint.bin");
    f.payload().vector(a);
    f.finish();
  }
  {
    CheckpointFile f(dir / "checkpoint.bin");  // as if an error cut the save short
    f.payload().vector(b);
  }
  ByteWriter expect;
  expect.vector(a);
  EXPECT_EQ(read_checkpoint(dir / "checkpoint.bin"), expect.bytes());
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoint.bin.tmp"));
}

TEST(CheckpointFile, AnUnwritableFolderThrowsAtFinishOnly) {
  const ScratchDir scratch("missing");
  const auto dir = scratch.path / "not_there";
  CheckpointFile f(dir / "checkpoint.bin");  // must not throw: other ranks may be mid-gather
  f.payload().value(1.0);
  try {
    f.finish();
    FAIL() << "finish() wrote into a folder that does not exist";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.bin"), std::string::npos) << e.what();
  }
}

TEST(CheckpointFile, DamageIsCaughtByTheChecksum) {
  const ScratchDir scratch("damaged");
  const auto dir = scratch.path;
  {
    CheckpointFile f(dir / "checkpoint.bin");
    f.payload().vector(std::vector<double>(1000000, 3.0));
    f.finish();
  }
  const auto size = std::filesystem::file_size(dir / "checkpoint.bin");
  {
    std::fstream io(dir / "checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(size - 5));
    io.put('\x7f');
  }
  EXPECT_THROW(read_checkpoint(dir / "checkpoint.bin"), Error);
}

TEST(CheckpointFile, ThePreviousOneIsKeptWholeAsPrev) {
  const ScratchDir scratch("prev");
  const auto dir = scratch.path;
  const std::vector<double> a(1000, 1.0), b(3000, 2.0);
  ByteWriter first, second;
  first.vector(a);
  second.vector(b);
  for (const auto *v : {&a, &b}) {
    CheckpointFile f(dir / "checkpoint.bin");
    f.payload().vector(*v);
    f.finish();
  }
  EXPECT_EQ(read_checkpoint(dir / "checkpoint.bin"), second.bytes());
  EXPECT_EQ(read_checkpoint(dir / "checkpoint.bin.prev"), first.bytes());
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoint.bin.prev.tmp"));
  {
    CheckpointFile f(dir / "checkpoint.bin");  // unfinished: neither file changes
    f.payload().value(5.0);
  }
  EXPECT_EQ(read_checkpoint(dir / "checkpoint.bin"), second.bytes());
  EXPECT_EQ(read_checkpoint(dir / "checkpoint.bin.prev"), first.bytes());
}

// A folder, a device or a FIFO as the checkpoint: a clear Error, not a read without end.
TEST(CheckpointFile, OnlyRegularFilesAreRead) {
  const ScratchDir scratch("special");
  const auto dir = scratch.path;
  std::filesystem::create_directories(dir / "folder");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  const std::vector<std::pair<std::filesystem::path, std::string>> cases = {
      {dir / "folder", "is a folder"}, {"/dev/zero", "not a regular file"}, {dir / "fifo", "not a regular file"},
      {dir / "missing", "no such file"}};
  for (const auto &[file, says] : cases) {
    try {
      read_checkpoint(file);
      ADD_FAILURE() << file << " was read";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace tribo
