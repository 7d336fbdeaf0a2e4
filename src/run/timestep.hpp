// The time step and its checks (docs/model.md section 2): the Rayleigh time
//   T_R = pi R_min sqrt(rho / G) / (0.1631 nu + 0.8766)
// and the contact law's contact time at the largest expected impact speed
// (laws/registry.hpp), for Hertz t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5).
// A step above 0.5 T_R or with t_c/dt < 10 is an error; above 0.2 T_R or
// with t_c/dt < 30 a warning. Settling, whose collisions are slower, takes by default
// the largest step within 0.4 T_R with t_c/dt >= 12, never below the run's.
#pragma once
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "walls/motion.hpp"

namespace tribo {

struct TimeStepReport {
  double rayleigh_time = 0;   // s, smallest over the particle materials
  double contact_time = 0;    // s, shortest (particle-particle or particle-wall)
  double expected_speed = 0;  // m/s
  double dt = 0;              // the step the run takes
  double settle_dt = 0;       // the step settling takes (placement.settle_dt, or chosen)
  bool chosen = false;        // dt was taken from the Rayleigh time
  std::vector<std::string> warnings;
};

double rayleigh_time(double radius, double density, double youngs_modulus, double poisson);

// Throws Error (naming simulation.dt) when the step is outside the stable range.
TimeStepReport choose_time_step(const Scenario &sc, const ContainerMotion &motion);
// Settling's step (TimeStepReport::settle_dt); throws Error naming placement.settle_dt when
// the scenario's is outside the stable range.
double settle_time_step(const Scenario &sc, const TimeStepReport &rep);
// With charging on, one warning for each material whose mechanical modulus is softened.
void softened_warnings(const Scenario &sc, std::vector<std::string> &warnings);
// One warning for each container vibration whose period output.series_every samples at only
// 1 to 4 phases: an exact multiple of the period, or p/q of it with q <= 4 (half, a third...).
void series_aliasing_warnings(const Scenario &sc, std::vector<std::string> &warnings);

}  // namespace tribo
