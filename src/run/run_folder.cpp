#include "run/run_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/binary.hpp"
#include "io/checkpoint.hpp"

namespace tribo {

RunFolderLock::RunFolderLock(const std::filesystem::path &dir) {
  const std::string file = (dir / ".lock").string();
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(fmt::format("cannot open the run folder's lock '{}': {}", file, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char pid[32] = {};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw Error(fmt::format("cannot lock the run folder '{}': {}", dir.string(), std::strerror(err)));
    const std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : std::string("unknown");
    throw Error(fmt::format("the run folder '{}' is in use by another tribodem process (pid {}); wait for it to "
                            "end or stop it first", dir.string(), holder.substr(0, holder.find('\n'))));
  }
  const std::string me = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // (the lock holds all the same; only the pid in the message of a second process is lost)
  }
}

RunFolderLock::~RunFolderLock() {
  if (fd_ < 0) return;
  // emptied, not removed: removing it would let a later process lock a file a third has open
  if (::ftruncate(fd_, 0) != 0) {
  }
  ::close(fd_);
}

namespace {

bool written_by_tribodem(const std::string &name) {
  static const std::regex top(
      "(scenario\\.resolved\\.toml|run\\.json|series\\.csv|species\\.csv|collisions\\.csv|departures\\.csv|bins\\.csv|splitter\\.csv|checkpoint\\.bin|"
      "checkpoint\\.bin\\.prev|(particles|walls|field)\\.pvd|summary\\.json|"
      "(charge_to_mass|histograms|bed|series|landing|separation)\\.png)(\\.tmp|\\.prev\\.tmp)?");
  return std::regex_match(name, top);
}

// The subfolders and the names of what tribodem writes in them.
const std::vector<std::pair<std::string, std::regex>> &subfolders() {
  static const std::vector<std::pair<std::string, std::regex>> list = {
      {"particles", std::regex("[0-9]{6}\\.csv(\\.tmp)?")},
      {"histograms", std::regex("[0-9]{6}\\.csv(\\.tmp)?")},
      {"snapshots", std::regex("(particles|walls|field)_[0-9]{6}\\.(vtp|vti)(\\.tmp)?")}};
  return list;
}

void remove_or_throw(const std::filesystem::path &p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
  if (ec) throw Error(fmt::format("--overwrite: cannot remove '{}': {}", p.string(), ec.message()));
}

void clear_run_folder(const std::filesystem::path &dir) {
  for (const auto &e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && written_by_tribodem(name)) remove_or_throw(e.path());
  }
  for (const auto &[sub, names] : subfolders()) {
    const auto d = dir / sub;
    if (!std::filesystem::is_directory(d) || std::filesystem::is_symlink(d)) continue;
    for (const auto &e : std::filesystem::directory_iterator(d))
      if (e.is_regular_file() && std::regex_match(e.path().filename().string(), names)) remove_or_throw(e.path());
    std::error_code ec;
    if (std::filesystem::is_empty(d, ec)) std::filesystem::remove(d, ec);  // a user's files keep theirs
  }
}

void check_or_clear(const std::filesystem::path &dir, bool overwrite) {
  std::vector<std::string> found;
  for (const auto &e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != ".lock") found.push_back(e.path().filename().string());
  if (found.empty()) return;
  if (!overwrite) {
    std::sort(found.begin(), found.end());
    throw Error(fmt::format("the run folder '{}' is not empty (it holds {}{}): give another folder, or `--overwrite` "
                            "to replace the run there (only the files tribodem writes are removed)",
                            dir.string(), found.front(), found.size() > 1 ? fmt::format(" and {} more", found.size() - 1) : ""));
  }
  clear_run_folder(dir);
}

}  // namespace

void prepare_run_folder(const std::filesystem::path &dir, bool overwrite) {
  try {
    check_or_clear(dir, overwrite);
  } catch (const std::filesystem::filesystem_error &e) {  // (an unreadable folder: an Error, exit 2)
    throw Error(fmt::format("cannot look into the run folder '{}': {}", dir.string(), e.code().message()));
  }
}

std::string fnv1a_text(const std::string &text) {
  return fmt::format("{:016x}", fnv1a(reinterpret_cast<const unsigned char *>(text.data()), text.size()));
}

std::optional<std::string> run_json_string(const std::filesystem::path &dir, const std::string &key) {
  std::ifstream in(dir / "run.json");
  if (!in) return std::nullopt;
  std::string head;  // the top-level keys come before the resolved scenario
  std::getline(in, head, '\0');
  head = head.substr(0, head.find("\"resolved_scenario\""));
  const std::regex field("\"" + key + "\": \"((?:[^\"\\\\]|\\\\.)*)\"");
  std::smatch m;
  if (!std::regex_search(head, m, field)) return std::nullopt;
  std::string out;  // undo json_string's escapes of '"' and '\'
  const std::string raw = m[1].str();
  for (std::size_t i = 0; i < raw.size(); ++i) out += (raw[i] == '\\' && i + 1 < raw.size()) ? raw[++i] : raw[i];
  return out;
}

namespace {

// Why a folder without a checkpoint cannot be resumed, from its run.json.
Error no_checkpoint(const std::filesystem::path &dir) {
  const auto status = run_json_string(dir, "status");
  if (status == "completed")
    return Error(fmt::format("the run in '{}' is completed (run.json status completed); nothing to resume", dir.string()));
  if (status) {
    const auto message = run_json_string(dir, "message").value_or("");
    return Error(fmt::format("the run in '{}' has no checkpoint to resume from (run.json status {}{}); start it again "
                             "with `tribodem run SCENARIO --out {} --overwrite`",
                             dir.string(), *status, message.empty() ? "" : ": " + message, dir.string()));
  }
  return Error(fmt::format("'{}' holds no checkpoint and no run.json: not a run folder to resume", dir.string()));
}

}  // namespace

std::vector<unsigned char> read_run_checkpoint(const std::filesystem::path &dir) {
  const auto file = dir / "checkpoint.bin", prev = dir / "checkpoint.bin.prev";
  std::error_code ec;
  const bool have = std::filesystem::exists(std::filesystem::symlink_status(file, ec));
  const bool have_prev = std::filesystem::is_regular_file(prev, ec);
  if (!have && !have_prev) throw no_checkpoint(dir);
  try {
    if (!have) throw Error("cannot open the checkpoint: no such file", SourcePlace{file.string()});
    return read_checkpoint(file);
  } catch (const Error &e) {
    if (!have_prev) throw;
    std::vector<unsigned char> payload;
    try {
      payload = read_checkpoint(prev);
    } catch (const Error &) {
      throw e;  // (the newer one's problem is the one to tell)
    }
    // the good one takes the damaged one's place: else the next checkpoint would make the damaged one .prev
    std::error_code moved;
    std::filesystem::rename(prev, file, moved);
    std::fprintf(stderr, "warning: %s\nwarning: resuming from the checkpoint before it, %s%s\n", e.what(), prev.c_str(),
                 moved ? "" : " (now checkpoint.bin)");
    return payload;
  }
}

Error scenario_mismatch(const std::filesystem::path &dir, const std::string &checkpoint_text) {
  const auto file = dir / "scenario.resolved.toml";
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto begun = run_json_string(dir, "scenario_fnv1a");
  if (begun && *begun == fnv1a_text(text) && *begun != fnv1a_text(checkpoint_text))
    return Error("the checkpoint belongs to another run (its scenario is not the one this run began with): was it "
                 "copied here from another run folder?",
                 SourcePlace{(dir / "checkpoint.bin").string()});
  if (begun && *begun == fnv1a_text(checkpoint_text))
    return Error("the run folder's scenario.resolved.toml was edited since the run began: it is not the scenario of "
                 "its checkpoint (put it back as it was)",
                 SourcePlace{file.string()});
  return Error("the run folder's scenario.resolved.toml is not the scenario of its checkpoint: either the file was "
               "edited, or the checkpoint belongs to another run",
               SourcePlace{file.string()});
}

}  // namespace tribo
