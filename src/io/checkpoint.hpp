// Checkpoint files: "TRIBOCKP", format version, tribodem version, payload size,
// payload checksum, payload. Written atomically (temporary file, fsync, rename),
// the previous one kept as checkpoint.bin.prev (a hard link moved into place, so
// that one of the two is always whole). A file of another format
// version, another program version or with a wrong checksum is refused.
#pragma once
#include <filesystem>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/binary.hpp"

namespace tribo {

// 2: the moments of inertia are no longer stored (they are 0.4 m R^2)
// 3: particles carry their label; 4: the lengths of series.csv and species.csv, not their text
// 5: particles carry the field's gradient; 6: the resolved text's floats are the shortest that round-trip
// 7: particles carry their position and charge at the field's last refresh, with the container's offset then
inline constexpr std::uint32_t kCheckpointFormat = 8;

// The payload is streamed into the file as it is written (`payload()`), and
// its size and checksum go into the head at finish(). Like AtomicFile, nothing
// throws before finish().
class CheckpointFile final : public ByteSink {
 public:
  explicit CheckpointFile(const std::filesystem::path &file);
  ByteWriter &payload() { return payload_; }
  void finish();
  void write(const unsigned char *data, std::size_t n) override;

 private:
  AtomicFile file_;
  ByteWriter payload_{this};
  std::size_t size_at_ = 0;  // where the head's payload size sits
};

// Returns the payload, verified.
std::vector<unsigned char> read_checkpoint(const std::filesystem::path &file);

}  // namespace tribo
