#include "run/progress.hpp"

#include <cmath>
#include <cstdio>

#include <unistd.h>

#include <fmt/format.h>

namespace tribo {
namespace {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60));
}

}  // namespace

std::string charge_to_mass_text(const Simulation &sim) {
  const auto &sc = sim.scenario();
  const auto &p = sim.particles();
  std::vector<double> mine(2 * sc.species.size(), 0.0);  // charge, mass of each species
  for (std::size_t i = 0; i < sim.owned(); ++i) {
    mine[2 * static_cast<std::size_t>(p.species[i])] += p.charge[i];
    mine[2 * static_cast<std::size_t>(p.species[i]) + 1] += p.mass[i];
  }
  const std::vector<double> all = sim.comm().all_gather(mine);
  std::string out;
  for (std::size_t s = 0; s < sc.species.size(); ++s) {
    double q = 0, m = 0;
    for (std::size_t k = 0; k < all.size(); k += mine.size()) {
      q += all[k + 2 * s];
      m += all[k + 2 * s + 1];
    }
    // 1 C/kg = 1e6 nC/g, as in species.csv
    fmt::format_to(std::back_inserter(out), "{}{} {:.4g} nC/g", s ? ", " : "", sc.species[s].name, m > 0 ? q / m * 1e6 : 0.0);
  }
  return out;
}

Progress::Progress(bool shown, const char *stage)
    : shown_(shown), stage_(stage), t0_(Clock::now()), last_line_(t0_), last_record_(t0_) {
  tty_ = shown_ && Comm::world().root() && isatty(STDERR_FILENO);
}

bool Progress::update(const Simulation &sim, std::int64_t done, std::int64_t total) {
  if (first_done_ < 0) first_done_ = done - 1;
  if (total <= 0) return false;
  // a tenth of the way passed (the same on every rank), or on the root's clock
  const bool tenth = done * 10 / total != (done - 1) * 10 / total;
  if (!tenth && (done & 255) != 0) return false;
  const auto now = Clock::now();
  const Comm &comm = sim.comm();
  const bool minute = now - last_record_ >= std::chrono::seconds(60);
  const bool half_second = now - last_line_ >= std::chrono::milliseconds(500);
  bool record = tenth || minute, line = shown_ && (tty_ ? half_second : record);
  if (comm.parallel()) {  // the root's clock decides for all
    std::vector<std::int64_t> flags{comm.root() && record, comm.root() && line};
    comm.sum(flags);
    record = flags[0] != 0;
    line = flags[1] != 0;
  }
  if (!line && !record) return false;
  if (record) last_record_ = now;
  if (!line) return record;
  last_line_ = now;
  const std::string qm = charge_to_mass_text(sim);  // (collective)
  if (!comm.root()) return record;
  const double el = std::chrono::duration<double>(now - t0_).count();
  const double rate = static_cast<double>(done - first_done_) / el;
  const double t_end = static_cast<double>(total) * sim.dt();
  const std::string text =
      fmt::format("{} t = {:.4g} s / {:.4g} s ({:.0f}%), {:.0f} steps/s, ETA {}, q/m {}", stage_,
                  sim.time(), t_end, 100.0 * static_cast<double>(done) / static_cast<double>(total), rate,
                  duration_text(static_cast<double>(total - done) / rate), qm);
  if (tty_) {
    std::fprintf(stderr, "\r  %s     ", text.c_str());
    open_line_ = true;
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
  return record;
}

void Progress::end() {
  if (open_line_) std::fputs("\n", stderr);
  open_line_ = false;
}

}  // namespace tribo
