// libFuzzer target: any bytes as a particles CSV (placement.from_csv).
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/error.hpp"
#include "io/particles_csv.hpp"
#include "scenario/scenario.hpp"

namespace {
const tribo::Scenario &scenario() {
  static const tribo::Scenario sc = tribo::parse_scenario(R"([[material]]
name = "PA"
density = 1140
youngs_modulus = 2.7e9
poisson_ratio = 0.39
[container]
size = [0.05, 0.05, 0.05]
material = "PA"
[[species]]
name = "PA"
material = "PA"
count = 0
radius = 1.5e-3
)", "fuzz");
  return sc;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  const std::string path = "/tmp/tribodem_fuzz_" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
  }
  try {
    const tribo::Particles p = tribo::read_particles_csv(scenario(), path);
    (void)p;
  } catch (const tribo::Error &) {
  }
  return 0;
}
