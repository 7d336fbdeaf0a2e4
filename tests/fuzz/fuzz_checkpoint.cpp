// libFuzzer target: any bytes as a checkpoint. The reader checks the header and
// the checksum; to reach the state reader as well, inputs starting with "RAW:"
// skip those checks and go straight to the payload.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "run/simulation.hpp"
#include "scenario/scenario.hpp"

namespace {
const tribo::Scenario &scenario() {
  static const tribo::Scenario sc = tribo::parse_scenario(R"([simulation]
dt = 1e-6
[[material]]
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
[charging]
enabled = true
)", "fuzz");
  return sc;
}

void restore(const std::uint8_t *p, std::size_t n) {
  tribo::ByteReader r(p, n, "fuzz checkpoint");
  (void)r.string();      // the resolved scenario's text
  (void)r.value<bool>();  // the field warning flag
  tribo::Simulation sim(scenario(), r);
  for (int s = 0; s < 2 && sim.particles().size() < 64; ++s) sim.step();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  try {
    if (size >= 4 && std::string(reinterpret_cast<const char *>(data), 4) == "RAW:") {
      restore(data + 4, size - 4);
      return 0;
    }
    const std::string path = "/tmp/tribodem_fuzz_" + std::to_string(getpid()) + ".bin";
    {
      std::ofstream out(path, std::ios::binary);
      out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
    }
    const auto payload = tribo::read_checkpoint(path);
    restore(payload.data(), payload.size());
  } catch (const tribo::Error &) {
  }
  return 0;
}
