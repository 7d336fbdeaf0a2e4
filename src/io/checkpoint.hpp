// Checkpoint files: "TRIBOCKP", format version, tribodem version, payload size,
// payload checksum, payload. Written atomically (temporary file, fsync, rename),
// the previous one kept as checkpoint.prev.bin. A file of another format
// version, another program version or with a wrong checksum is refused.
#pragma once
#include <filesystem>
#include <vector>

#include "io/binary.hpp"

namespace tribo {

inline constexpr std::uint32_t kCheckpointFormat = 1;

void write_checkpoint(const std::filesystem::path &file, const ByteWriter &payload);
// Returns the payload, verified.
std::vector<unsigned char> read_checkpoint(const std::filesystem::path &file);

}  // namespace tribo
