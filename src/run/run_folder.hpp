// The run folder as a whole: one process at a time (a lock held with flock),
// a new run only into an empty folder (or with --overwrite, which clears what
// tribodem wrote there and nothing else), and what run.json says of a run.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace tribo {

// Holds `<dir>/.lock` (flock, exclusive) for as long as it lives, with this
// process's pid in it; a folder another process holds throws Error naming its pid.
class RunFolderLock {
 public:
  explicit RunFolderLock(const std::filesystem::path &dir);
  ~RunFolderLock();
  RunFolderLock(const RunFolderLock &) = delete;
  RunFolderLock &operator=(const RunFolderLock &) = delete;

 private:
  int fd_ = -1;
};

// Throws Error when `dir` holds anything but the lock, unless `overwrite`: then
// removes the files tribodem writes into a run folder (their names are known)
// and leaves every other file as it is.
void prepare_run_folder(const std::filesystem::path &dir, bool overwrite);

// The checkpoint's payload; from checkpoint.bin.prev, said on stderr, when
// checkpoint.bin is damaged or missing (.prev then replaces it). Without either, Error says why from run.json
// (a completed run, one stopped before its first checkpoint).
std::vector<unsigned char> read_run_checkpoint(const std::filesystem::path &dir);

// The Error for a checkpoint of another scenario than scenario.resolved.toml:
// a checkpoint of another run, or an edited file, when run.json's hash can tell.
Error scenario_mismatch(const std::filesystem::path &dir, const std::string &checkpoint_text);

// The hash recorded in run.json ("scenario_fnv1a") of a resolved scenario's text.
std::string fnv1a_text(const std::string &text);

// A top-level string value of run.json ("status", "message", ...), when there is one.
std::optional<std::string> run_json_string(const std::filesystem::path &dir, const std::string &key);

}  // namespace tribo
