// The run folder: one process at a time (the lock), a new run only into an empty
// folder, and --overwrite removing tribodem's files and nothing else.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include <unistd.h>

#include "core/error.hpp"
#include "io/json.hpp"
#include "run/run_folder.hpp"

namespace tribo {
namespace {

std::filesystem::path fresh_dir(const std::string &name) {
  const auto d = std::filesystem::temp_directory_path() / ("tribodem_run_folder_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void touch(const std::filesystem::path &p) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << "x\n";
}

TEST(RunFolder, ASecondLockIsRefusedWithTheHoldersPid) {
  const auto dir = fresh_dir("lock");
  {
    RunFolderLock first(dir);
    try {
      RunFolderLock second(dir);  // another open file description: flock refuses it as it would another process
      FAIL() << "locked twice";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(::getpid())), std::string::npos) << e.what();
    }
  }
  RunFolderLock again(dir);  // released with the first
  EXPECT_NO_THROW(prepare_run_folder(dir, false));  // the lock alone leaves the folder empty
}

TEST(RunFolder, ANonEmptyFolderIsRefusedAndOverwriteClearsOnlyTribodemsFiles) {
  const auto dir = fresh_dir("overwrite");
  const char *ours[] = {"series.csv", "species.csv", "collisions.csv", "run.json", "scenario.resolved.toml",
                        "checkpoint.bin", "checkpoint.bin.prev", "checkpoint.bin.tmp", "particles.pvd", "walls.pvd",
                        "summary.json", "bed.png", "particles/000000.csv", "histograms/000003.csv",
                        "snapshots/particles_000001.vtp", "snapshots/field_000001.vti"};
  const char *theirs[] = {"notes.txt", "series.csv.bak", "particles/mine.csv", "snapshots/view.pvsm", "analysis/fit.py"};
  for (const char *f : ours) touch(dir / f);
  for (const char *f : theirs) touch(dir / f);
  EXPECT_THROW(prepare_run_folder(dir, false), Error);
  EXPECT_TRUE(std::filesystem::exists(dir / "checkpoint.bin"));
  prepare_run_folder(dir, true);
  for (const char *f : ours) EXPECT_FALSE(std::filesystem::exists(dir / f)) << f;
  for (const char *f : theirs) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "histograms"));  // emptied, so removed
}

}  // namespace
}  // namespace tribo

// run.json is strict JSON: a figure that is not finite is null, never NaN or inf
TEST(RunJson, NumbersThatAreNotFiniteAreNull) {
  EXPECT_EQ(fmt::format("{:.6g}", tribo::JsonNumber{1.0 / 3.0}), "0.333333");
  EXPECT_EQ(fmt::format("{}", tribo::JsonNumber{0.8}), "0.8");
  EXPECT_EQ(fmt::format("{:.6g}", tribo::JsonNumber{std::numeric_limits<double>::quiet_NaN()}), "null");
  EXPECT_EQ(fmt::format("{:.9g}", tribo::JsonNumber{std::numeric_limits<double>::infinity()}), "null");
  EXPECT_EQ(fmt::format("{}", tribo::JsonNumber{-std::numeric_limits<double>::infinity()}), "null");
  EXPECT_EQ(tribo::json_string("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000a\"");
}
