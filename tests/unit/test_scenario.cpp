#include <gtest/gtest.h>

#include "helpers.hpp"
#include "scenario/scenario.hpp"
#include "scenario/validate.hpp"
#include "run/timestep.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <unistd.h>

using namespace tribo;

namespace {

const char *kGood = R"([simulation]
duration = "0.5 s"
dt = "1 us"

[[material]]
name = "PA"
density = "1140 kg/m^3"
youngs_modulus = "2.7 GPa"
poisson_ratio = 0.39
work_function = "4.3 eV"

[container]
size = ["60 mm", "60 mm", "80 mm"]
material = "PA"

[[container.vibration]]
amplitude = "0.5 mm"
frequency = "50 Hz"
phase = "90 deg"

[[species]]
name = "PA"
material = "PA"
count = 10
radius = { distribution = "normal", mean = "1.5 mm", std = "0.1 mm" }
)";

// The error a scenario text raises, or "" when it loads.
std::string error_of(const std::string &text, const std::vector<std::string> &sets = {}) {
  try {
    parse_scenario(text, "s.toml", sets);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string &from, const std::string &to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(Scenario, LoadsWithUnitsAndDefaults) {
  const Scenario sc = parse_scenario(kGood, "s.toml");
  EXPECT_DOUBLE_EQ(sc.duration, 0.5);
  EXPECT_DOUBLE_EQ(*sc.dt, 1e-6);
  EXPECT_DOUBLE_EQ(sc.gravity, 9.81);
  EXPECT_DOUBLE_EQ(sc.materials[0].density, 1140);
  EXPECT_NEAR(sc.materials[0].work_function, 4.3, 1e-12);  // volts
  EXPECT_DOUBLE_EQ(sc.materials[0].mechanical_youngs_modulus, 2.7e9);
  EXPECT_DOUBLE_EQ(sc.container.size.z, 0.08);
  EXPECT_NEAR(sc.container.vibration[0].phase, M_PI / 2, 1e-15);
  EXPECT_DOUBLE_EQ(sc.container.vibration[0].direction.z, 1.0);
  EXPECT_EQ(sc.species[0].radius.kind, RadiusDistribution::Kind::Normal);
  EXPECT_NEAR(sc.species[0].radius.min, 1.2e-3, 1e-15);
  EXPECT_NEAR(sc.species[0].radius.max, 1.8e-3, 1e-15);
  // the resolved table holds every key, in SI
  EXPECT_DOUBLE_EQ(sc.resolved["contact"]["restitution"].value<double>().value(), 0.8);
  EXPECT_DOUBLE_EQ(sc.resolved["output"]["series_every"].value<double>().value(), 0.007);
}

TEST(Scenario, OverridesFromTheCommandLine) {
  const Scenario sc = parse_scenario(kGood, "s.toml",
                                     {"simulation.duration=\"2 s\"", "species.0.count=7", "container.size=[0.1,0.1,0.2]",
                                      "material[0].poisson_ratio=0.3"});
  EXPECT_DOUBLE_EQ(sc.duration, 2.0);
  EXPECT_EQ(*sc.species[0].count, 7);
  EXPECT_DOUBLE_EQ(sc.container.size.z, 0.2);
  EXPECT_DOUBLE_EQ(sc.materials[0].poisson_ratio, 0.3);
  // an override is checked like a value in the file, and its place says so
  const std::string e = error_of(kGood, {"simulation.duration=\"3 mm\""});
  EXPECT_NE(e.find("--set simulation.duration"), std::string::npos) << e;
  EXPECT_NE(e.find("wants a time"), std::string::npos) << e;
  EXPECT_NE(error_of(kGood, {"species.3.count=1"}).find("has no entry 3"), std::string::npos);
}

TEST(Scenario, ErrorsNameLineColumnAndKey) {
  // wrong dimension: "frequency" on line 18
  std::string e = error_of(replace(kGood, "frequency = \"50 Hz\"", "frequency = \"50 mm\""));
  EXPECT_NE(e.find("s.toml:18:13: 'frequency' wants a frequency"), std::string::npos) << e;
  EXPECT_NE(e.find("(a length)"), std::string::npos) << e;
  // unknown key with a suggestion
  e = error_of(replace(kGood, "duration = ", "duraton = "));
  EXPECT_NE(e.find("s.toml:2:1: unknown key 'duraton' in [simulation] (did you mean 'duration'?)"), std::string::npos) << e;
  // wrong type
  e = error_of(replace(kGood, "count = 10", "count = \"ten\""));
  EXPECT_NE(e.find("s.toml:24:9: 'count' wants an integer, got a string"), std::string::npos) << e;
  // out of range
  e = error_of(replace(kGood, "poisson_ratio = 0.39", "poisson_ratio = 0.7"));
  EXPECT_NE(e.find("s.toml:9:17: 'poisson_ratio' must lie in"), std::string::npos) << e;
  // unknown unit
  e = error_of(replace(kGood, "\"2.7 GPa\"", "\"2.7 GPascal\""));
  EXPECT_NE(e.find("s.toml:8:18:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown unit 'GPascal'"), std::string::npos) << e;
  // a name that does not exist
  e = error_of(replace(kGood, "material = \"PA\"\ncount", "material = \"PB\"\ncount"));
  EXPECT_NE(e.find("s.toml:23:12: no material named 'PB'"), std::string::npos) << e;
  // missing required key
  e = error_of(replace(kGood, "size = [\"60 mm\", \"60 mm\", \"80 mm\"]\n", ""));
  EXPECT_NE(e.find("[container] is missing 'size'"), std::string::npos) << e;
  EXPECT_NE(e.find("s.toml:12:1:"), std::string::npos) << e;
  // not TOML at all
  e = error_of("[simulation\nduration = 1");
  EXPECT_NE(e.find("s.toml:1:"), std::string::npos) << e;
  // a vector of the wrong length
  e = error_of(replace(kGood, "[\"60 mm\", \"60 mm\", \"80 mm\"]", "[\"60 mm\", \"60 mm\"]"));
  EXPECT_NE(e.find("s.toml:13:8: 'size' wants three values"), std::string::npos) << e;
  // a bad choice
  e = error_of(std::string(kGood) + "[contact]\nmodel = \"hooke\"\n");
  EXPECT_NE(e.find("'model' wants one of \"hertz-mindlin\", \"linear\""), std::string::npos) << e;
}

TEST(Scenario, EditDistance) {
  EXPECT_EQ(edit_distance("duraton", "duration"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(Scenario, TheResolvedScenarioLoadsBackToItself) {
  // a run folder's scenario.resolved.toml is what `tribodem resume` reads
  for (const char *file : {"examples/pa_pc_vibrated_bed/scenario.toml", "examples/pa_pc_vibrated_bed/full.toml",
                           "examples/pa_pc_vibrated_bed/with_electrodes.toml", "examples/vibrated_bed/scenario.toml",
                           "bench/bed/vibrate.toml"}) {
    const Scenario a = load_scenario(std::string(TRIBODEM_SOURCE_DIR) + "/" + file);
    const std::string text = resolved_toml(a);
    const Scenario b = parse_scenario(text, "resolved.toml");
    EXPECT_EQ(text, resolved_toml(b)) << file;
    // the same doubles, bit for bit: toml++'s own text prints every digit
    std::ostringstream full_a, full_b;
    full_a << a.resolved;
    full_b << b.resolved;
    EXPECT_EQ(full_a.str(), full_b.str()) << file;
  }
}

TEST(Scenario, TheResolvedScenarioPrintsShortestNumbers) {
  const Scenario sc = load_scenario(std::string(TRIBODEM_SOURCE_DIR) + "/examples/vibrated_bed/scenario.toml",
                                    {"simulation.dt=1e-6", "simulation.duration=0.1"});
  const std::string text = resolved_toml(sc);
  EXPECT_NE(text.find("restitution = 0.8\n"), std::string::npos) << text;
  EXPECT_NE(text.find("duration = 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("youngs_modulus = 2700000000.0\n"), std::string::npos) << text;  // a float still
  EXPECT_EQ(text.find("000000000000"), std::string::npos) << text;  // no 0.80000000000000004
  EXPECT_EQ(text.find("999999999999"), std::string::npos) << text;
}

TEST(Scenario, EchoedKeysAndValuesStayShort) {
  // a megabyte of key in the file, and on the command line: the message shows 60 characters of it
  const std::string key(1 << 20, 'k');
  std::string e = error_of(key + " = 1\n" + kGood);
  EXPECT_NE(e.find("unknown key 'kkkk"), std::string::npos) << e.substr(0, 200);
  EXPECT_LT(e.size(), 400u);
  e = error_of(kGood, {"simulation." + key + "=1"});
  EXPECT_EQ(e.rfind("--set simulation.kkkk", 0), 0u) << e.substr(0, 200);
  EXPECT_LT(e.size(), 400u);
  e = error_of(kGood, {"simulation.duration=\"" + key + "\""});
  EXPECT_LT(e.size(), 400u);
}

TEST(Scenario, OversizedScenarioFilesAreRefusedUnread) {
  const auto file = std::filesystem::temp_directory_path() / fmt::format("tribodem_big_{}.toml", ::getpid());
  { std::ofstream(file) << kGood; }
  std::filesystem::resize_file(file, (16u << 20) + 1);  // sparse: nothing is written
  std::string e;
  try {
    load_scenario(file);
  } catch (const Error &err) {
    e = err.what();
  }
  std::filesystem::remove(file);
  EXPECT_NE(e.find("more than the 16 MiB it may hold"), std::string::npos) << e;
}

TEST(Scenario, ASoftenedModulusWithChargingIsWarnedOf) {
  const auto warnings = [](const std::string &text) {
    const Scenario sc = parse_scenario(text, "s.toml");
    std::vector<std::string> w;
    softened_warnings(sc, w);
    return w;
  };
  const std::string soft = replace(kGood, "youngs_modulus = \"2.7 GPa\"\n",
                                   "youngs_modulus = \"2.7 GPa\"\nmechanical_youngs_modulus = \"27 MPa\"\n");
  const auto charged = warnings(soft + "[charging]\nenabled = true\n");
  ASSERT_EQ(charged.size(), 1u);
  EXPECT_NE(charged[0].find("'PA' is softened 100 times"), std::string::npos) << charged[0];
  EXPECT_TRUE(warnings(soft).empty());                                  // no charging: nothing to warn of
  EXPECT_TRUE(warnings(std::string(kGood) + "[charging]\nenabled = true\n").empty());  // the real modulus
}

TEST(Scenario, ASeriesIntervalThatAliasesTheVibrationIsWarnedOf) {
  const auto warnings = [](const std::string &every) {
    const Scenario sc = parse_scenario(std::string(kGood) + "[output]\nseries_every = \"" + every + "\"\n", "s.toml");
    std::vector<std::string> w;
    series_aliasing_warnings(sc, w);
    return w;
  };
  // 50 Hz: a 20 ms period
  const auto half = warnings("10 ms");
  ASSERT_EQ(half.size(), 1u);
  EXPECT_NE(half[0].find("is 1/2 of the vibration period"), std::string::npos) << half[0];
  EXPECT_NE(half[0].find("only 2 phases"), std::string::npos) << half[0];
  const auto twice = warnings("40 ms");
  ASSERT_EQ(twice.size(), 1u);
  EXPECT_NE(twice[0].find("is 2 times the vibration period"), std::string::npos) << twice[0];
  EXPECT_EQ(warnings("20 ms").size(), 1u);
  EXPECT_EQ(warnings("5 ms").size(), 1u);    // a quarter: 4 phases
  const auto three_quarters = warnings("15 ms");
  ASSERT_EQ(three_quarters.size(), 1u);
  EXPECT_NE(three_quarters[0].find("is 3/4 of"), std::string::npos) << three_quarters[0];
  EXPECT_TRUE(warnings("8 ms").empty());     // 2/5: 5 phases
  EXPECT_TRUE(warnings("7 ms").empty());     // 7/20: 20 phases
  EXPECT_TRUE(warnings("2 ms").empty());     // a tenth: 10 phases a period resolve it
  EXPECT_TRUE(warnings("3 ms").empty());
  // the default samples every phase of the bundled 50 Hz
  const Scenario sc = parse_scenario(kGood, "s.toml");
  std::vector<std::string> w;
  series_aliasing_warnings(sc, w);
  EXPECT_TRUE(w.empty());
}
