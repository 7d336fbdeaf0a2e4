// A byte buffer for checkpoints: values and vectors of trivially copyable
// types, strings; read back in the same order. A reader that runs past the
// end or meets an impossible length throws Error instead of crashing.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace tribo {

// FNV-1a, 64 bits: a checksum that catches damaged files (not an adversary).
// Pass the last value back as `h` to go on over the next bytes.
inline constexpr std::uint64_t kFnvBasis = 0xcbf29ce484222325ULL;
inline std::uint64_t fnv1a(const unsigned char *p, std::size_t n, std::uint64_t h = kFnvBasis) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

// Where a streaming ByteWriter sends its bytes.
class ByteSink {
 public:
  virtual void write(const unsigned char *data, std::size_t n) = 0;

 protected:
  ~ByteSink() = default;
};

// In memory, or streamed to a sink a few MiB at a time with a running size and
// checksum, so that a checkpoint never holds a second copy of the state.
class ByteWriter {
 public:
  ByteWriter() = default;
  explicit ByteWriter(ByteSink *sink) : sink_(sink) {}
  template <typename T>
  void value(const T &v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(reinterpret_cast<const unsigned char *>(&v), sizeof(T));
  }
  template <typename T>
  void vector(const std::vector<T> &v) {
    vector_prefix(v, v.size());
  }
  // the first n items of v, written as vector() writes a vector of n
  template <typename T>
  void vector_prefix(const std::vector<T> &v, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(n);
    append(reinterpret_cast<const unsigned char *>(v.data()), n * sizeof(T));
  }
  void string(const std::string &s) {
    value<std::uint64_t>(s.size());
    append(reinterpret_cast<const unsigned char *>(s.data()), s.size());
  }
  // in memory only: what was written
  const std::vector<unsigned char> &bytes() const { return bytes_; }
  // streaming: sends what is held; then the size and checksum of all that was written
  void flush() {
    if (sink_ && !bytes_.empty()) send(bytes_.data(), bytes_.size());
    if (sink_) bytes_.clear();
  }
  std::uint64_t size() const { return sent_ + bytes_.size(); }
  std::uint64_t checksum() const { return fnv1a(bytes_.data(), bytes_.size(), sum_); }

 private:
  static constexpr std::size_t kChunk = std::size_t{4} << 20;
  void append(const unsigned char *b, std::size_t n) {
    if (sink_ && bytes_.size() + n > kChunk) {
      flush();
      if (n > kChunk / 4) return send(b, n);  // large arrays go straight through
    }
    bytes_.insert(bytes_.end(), b, b + n);
  }
  void send(const unsigned char *b, std::size_t n) {
    sum_ = fnv1a(b, n, sum_);
    sent_ += n;
    sink_->write(b, n);
  }
  ByteSink *sink_ = nullptr;
  std::vector<unsigned char> bytes_;
  std::uint64_t sent_ = 0, sum_ = kFnvBasis;
};

class ByteReader {
 public:
  ByteReader(const unsigned char *data, std::size_t size, std::string what) : data_(data), size_(size), what_(std::move(what)) {}
  template <typename T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    if constexpr (std::is_same_v<T, bool>) {
      // not every byte is a bool: read it as a byte (found by the checkpoint fuzzer)
      const auto b = value<unsigned char>();
      if (b > 1) fail();
      return b == 1;
    }
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <typename T>
  void vector(std::vector<T> &v) {
    const auto n = value<std::uint64_t>();
    if (n > (size_ - at_) / (sizeof(T) ? sizeof(T) : 1)) fail();
    v.resize(static_cast<std::size_t>(n));
    need(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), data_ + at_, v.size() * sizeof(T));
    at_ += v.size() * sizeof(T);
  }
  std::string string() {
    const auto n = value<std::uint64_t>();
    if (n > size_ - at_) fail();
    std::string s(reinterpret_cast<const char *>(data_ + at_), static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  bool done() const { return at_ == size_; }

 private:
  void need(std::size_t n) {
    if (n > size_ - at_) fail();
  }
  [[noreturn]] void fail() const { throw Error(what_ + " is truncated or damaged"); }
  const unsigned char *data_;
  std::size_t size_, at_ = 0;
  std::string what_;
};

}  // namespace tribo
