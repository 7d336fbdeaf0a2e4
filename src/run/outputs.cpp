#include "run/outputs.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/particles_csv.hpp"

namespace tribo {

RunOutputs::RunOutputs(std::filesystem::path dir, const Simulation &sim)
    : dir_(std::move(dir)), particles_pvd_(dir_ / "particles.pvd"), walls_pvd_(dir_ / "walls.pvd") {
  std::filesystem::create_directories(dir_ / "particles");
  std::filesystem::create_directories(dir_ / "snapshots");
  series_ = "time_s,ke_translational_J,ke_rotational_J,com_height_m,top_height_m,contacts_particle,contacts_wall,"
            "container_offset_z_m";
  for (const auto &w : sim.walls()) series_ += fmt::format(",force_{}_N", w.name);
  series_ += "\n";
}

void RunOutputs::series_row(const Simulation &sim) {
  const Observables o = sim.observe();
  fmt::format_to(std::back_inserter(series_), "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.9g}", o.time,
                 o.ke_translational, o.ke_rotational, o.com_height, o.top_height, o.contacts_particle, o.contacts_wall,
                 o.container_offset.z);
  for (double f : o.wall_normal_force) fmt::format_to(std::back_inserter(series_), ",{:.9g}", f);
  series_ += "\n";
  write_file_atomically(dir_ / "series.csv", series_);
}

void RunOutputs::particles_csv(const Simulation &sim) {
  write_file_atomically(dir_ / "particles" / fmt::format("{:06d}.csv", csv_count_++),
                        tribo::particles_csv(sim.particles(), sim.scenario()));
}

void RunOutputs::snapshot(const Simulation &sim) {
  const std::string pname = fmt::format("snapshots/particles_{:06d}.vtp", snapshot_count_);
  const std::string wname = fmt::format("snapshots/walls_{:06d}.vtp", snapshot_count_);
  ++snapshot_count_;
  write_file_atomically(dir_ / pname, particles_vtp(sim.particles()));
  const auto &c = sim.scenario().container;
  write_file_atomically(dir_ / wname, walls_vtp(sim.walls(), sim.wall_points(), c.origin, c.size,
                                                std::max({c.size.x, c.size.y, c.size.z})));
  particles_pvd_.add(sim.time(), pname);
  walls_pvd_.add(sim.time(), wname);
}

}  // namespace tribo
