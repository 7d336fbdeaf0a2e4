// libFuzzer target: any bytes as a scenario file. A bad one must raise Error,
// never crash, hang or allocate without bound.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  try {
    const tribo::Scenario sc = tribo::parse_scenario(std::string(reinterpret_cast<const char *>(data), size), "fuzz.toml");
    (void)sc;
  } catch (const tribo::Error &) {
  }
  return 0;
}
