// The one error type of tribodem: a message, where in the input it comes from
// (file:line:column, possibly empty) and the key it concerns. Thrown during
// set-up and on instabilities, caught in main; the library never exits.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace tribo {

struct SourcePlace {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;  // "file:line:col" or "file" or ""
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string &message, SourcePlace place = {}, std::string key = {});
  const SourcePlace &place() const { return place_; }
  const std::string &key() const { return key_; }
  const std::string &message() const { return message_; }

 private:
  SourcePlace place_;
  std::string key_;
  std::string message_;
};

// Text from the input as a message may echo it: at most `max` characters (then
// "..."), control characters escaped, so a 1 MB key or a binary cell stays short.
std::string brief(std::string_view text, std::size_t max = 60);

}  // namespace tribo
