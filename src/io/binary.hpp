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

class ByteWriter {
 public:
  template <typename T>
  void value(const T &v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto *b = reinterpret_cast<const unsigned char *>(&v);
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  template <typename T>
  void vector(const std::vector<T> &v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(v.size());
    const auto *b = reinterpret_cast<const unsigned char *>(v.data());
    bytes_.insert(bytes_.end(), b, b + v.size() * sizeof(T));
  }
  // the first n items of v, written as vector() writes a vector of n
  template <typename T>
  void vector_prefix(const std::vector<T> &v, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(n);
    const auto *b = reinterpret_cast<const unsigned char *>(v.data());
    bytes_.insert(bytes_.end(), b, b + n * sizeof(T));
  }
  void string(const std::string &s) {
    value<std::uint64_t>(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  const std::vector<unsigned char> &bytes() const { return bytes_; }
  void reserve(std::size_t total) { bytes_.reserve(total); }  // when the size is known: no growth by doubling

 private:
  std::vector<unsigned char> bytes_;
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

// FNV-1a, 64 bits: a checksum that catches damaged files (not an adversary).
inline std::uint64_t fnv1a(const unsigned char *p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

}  // namespace tribo
