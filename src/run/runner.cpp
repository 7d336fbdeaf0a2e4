#include "run/runner.hpp"

#include <cmath>

#include <fmt/format.h>

#include "run/run.hpp"
#include "run/timestep.hpp"
#include "walls/motion.hpp"

namespace tribo {

std::string describe_setup(const Scenario &sc) {
  const ContainerMotion motion(sc.container.vibration);
  const TimeStepReport ts = choose_time_step(sc, motion);
  std::string out;
  fmt::format_to(std::back_inserter(out), "scenario      {}\n", sc.source_file);
  fmt::format_to(std::back_inserter(out), "Rayleigh time {:.4g} s (smallest radius, mechanical modulus)\n", ts.rayleigh_time);
  fmt::format_to(std::back_inserter(out), "contact time  {:.4g} s (Hertz, at {:.3g} m/s expected impact speed)\n",
                 ts.contact_time, ts.expected_speed);
  fmt::format_to(std::back_inserter(out), "time step     {:.4g} s{} = {:.3f} T_R, t_c/dt = {:.1f}\n", ts.dt,
                 ts.chosen ? " (chosen)" : "", ts.dt / ts.rayleigh_time, ts.contact_time / ts.dt);
  if (motion.moves())
    fmt::format_to(std::back_inserter(out), "vibration     Gamma = {:.3g}, peak speed {:.3g} m/s\n", motion.gamma(sc.gravity),
                   motion.peak_speed());
  const double steps = sc.steps ? static_cast<double>(*sc.steps) : std::ceil(sc.duration / ts.dt);
  if (sc.settle > 0)
    fmt::format_to(std::back_inserter(out), "settling      step {:.4g} s = {:.3f} T_R, t_c/dt = {:.1f}, then motion quenched in {:.3g} s\n",
                   ts.settle_dt, ts.settle_dt / ts.rayleigh_time, ts.contact_time / ts.settle_dt, sc.settle_quench);
  fmt::format_to(std::back_inserter(out), "steps         {:.0f} (+ at most {:.0f} settling)\n", steps,
                 std::ceil(sc.settle / ts.settle_dt));
  for (const auto &w : ts.warnings) fmt::format_to(std::back_inserter(out), "warning: {}\n", w);
  return out;
}

int run_scenario(const Scenario &sc, const RunOptions &opt) {
  Run run(sc, opt);
  run.settle();
  return run.finish();
}

int resume_run(const std::filesystem::path &dir, const RunOptions &opt) { return Run::resume(dir, opt)->finish(); }

}  // namespace tribo
