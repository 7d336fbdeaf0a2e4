#include "run/run_record.hpp"

#include <fstream>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/json.hpp"
#include "run/flow_outputs.hpp"
#include "run/run_folder.hpp"

namespace tribo {
namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

const char *settle_end_name(SettleReport::End e) {
  return e == SettleReport::End::AtRest ? "at rest" : e == SettleReport::End::MaxTime ? "maximum time" : "interrupted";
}

// the hash of the resolved scenario the run began with: a checkpoint of another run has another
std::string scenario_hash(const Scenario &sc) {
  return fnv1a_text(resolved_text(sc));
}

}  // namespace

std::string resolved_text(const Scenario &sc) {
  return "# The scenario as run: every key, SI units, defaults filled.\n" + resolved_toml(sc) + "\n";
}

void write_run_json(const std::filesystem::path &dir, const Simulation *sim, const Scenario &sc, const RunRecord &r) {
  if (!Comm::world().root()) return;
  std::ostringstream resolved;
  resolved << toml::json_formatter{sc.resolved};
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const double n = static_cast<double>(r.particles);
  const double ns = ns_per_particle_step(r);
  std::string out = "{\n";
  fmt::format_to(std::back_inserter(out), "  \"program\": \"tribodem\",\n  \"version\": \"{}\",\n", TRIBODEM_VERSION);
  fmt::format_to(std::back_inserter(out), "  \"status\": {},\n  \"message\": {},\n", json_string(r.status), json_string(r.message));
  fmt::format_to(std::back_inserter(out), "  \"scenario_file\": {},\n  \"scenario_fnv1a\": \"{}\",\n",
                 json_string(sc.source_file), scenario_hash(sc));
  fmt::format_to(std::back_inserter(out),
                 "  \"machine\": {{\"hostname\": {}, \"cpu\": {}, \"hardware_threads\": {}}},\n",
                 json_string(host), json_string(cpu_model()), std::thread::hardware_concurrency());
  fmt::format_to(std::back_inserter(out), "  \"threads\": {},\n  \"ranks\": {},\n  \"particles\": {},\n  \"steps\": {},\n",
                 r.threads, Comm::world().size(), static_cast<std::int64_t>(n), r.steps);
  if (sim && Comm::world().parallel())
    fmt::format_to(std::back_inserter(out), "  \"load_imbalance\": {:.4g},\n  \"migrations\": {},\n  \"ghosts\": {},\n",
                   JsonNumber{sim->decomposition().imbalance()}, r.migrations, r.ghosts);
  if (sim) {
    const auto &ts = sim->timestep_report();
    fmt::format_to(std::back_inserter(out),
                   "  \"dt_s\": {:.9g},\n  \"rayleigh_time_s\": {:.9g},\n  \"contact_time_s\": {:.9g},\n"
                   "  \"gamma\": {:.6g},\n  \"simulated_time_s\": {:.9g},\n  \"neighbor_builds\": {},\n"
                   "  \"charging\": {},\n  \"charging_speedup\": {},\n",
                   JsonNumber{sim->dt()}, JsonNumber{ts.rayleigh_time}, JsonNumber{ts.contact_time},
                   JsonNumber{sim->motion().gamma(sc.gravity)}, JsonNumber{sim->time()}, sim->neighbors().builds(),
                   sc.charging.enabled ? "true" : "false", JsonNumber{sc.charging.speedup});
    if (sim->flow().on)
      fmt::format_to(std::back_inserter(out), "  \"flow\": {},\n", flow_json(sc, sim->flow(), sim->population()));
    if (const auto &m = sim->mesh_parameters())
      fmt::format_to(std::back_inserter(out),
                     "  \"mesh\": {{\"cutoff_m\": {:.6g}, \"alpha_per_m\": {:.6g}, \"spacing_m\": {:.6g}, \"nodes\": [{}, {}, {}]}},\n",
                     JsonNumber{m->cutoff}, JsonNumber{m->alpha}, JsonNumber{m->spacing}, m->nodes[0], m->nodes[1], m->nodes[2]);
  }
  if (const auto &st = r.settling)
    fmt::format_to(std::back_inserter(out),
                   "  \"settling\": {{\"ended\": \"{}\", \"time_s\": {:.6g}, \"max_time_s\": {:.6g}, "
                   "\"kinetic_energy_per_grain_J\": {:.6g}, \"kinetic_energy_per_mgd\": {:.6g}, "
                   "\"rest_energy_per_mgd\": {:.6g}, \"rest_threshold_J\": {:.6g}, \"dt_s\": {:.6g}, "
                   "\"quench_s\": {:.6g}}},\n",
                   settle_end_name(st->end), JsonNumber{st->time}, JsonNumber{sc.settle}, JsonNumber{st->energy},
                   JsonNumber{st->energy_ratio}, JsonNumber{sc.settle_rest_energy}, JsonNumber{st->threshold},
                   JsonNumber{sim ? sim->timestep_report().settle_dt : 0.0}, JsonNumber{sc.settle_quench});
  if (!r.final_csv.empty() && sim)
    fmt::format_to(std::back_inserter(out),
                   "  \"final_state\": {{\"time_s\": {:.9g}, \"particles_csv\": {}, \"particles_vtp\": {}, "
                   "\"walls_vtp\": {}}},\n",
                   JsonNumber{sim->time()}, json_string(r.final_csv), json_string(r.final_vtp), json_string(r.final_walls));
  fmt::format_to(std::back_inserter(out),
                 "  \"settle_wall_time_s\": {:.6g},\n  \"wall_time_s\": {:.6g},\n  \"ns_per_particle_step\": {:.6g},\n",
                 JsonNumber{r.settle_wall_s}, JsonNumber{r.wall_s}, JsonNumber{ns});
  fmt::format_to(std::back_inserter(out),
                 "  \"time_split_s\": {{\"exchange\": {:.6g}, \"rebuild\": {:.6g}, \"field\": {:.6g}}},\n",
                 JsonNumber{r.times.exchange}, JsonNumber{r.times.rebuild}, JsonNumber{r.times.field});
  out += "  \"resolved_scenario\": " + resolved.str() + "\n}\n";
  write_file_atomically(dir / "run.json", out);
}

double ns_per_particle_step(const RunRecord &r) {
  const double particle_steps =
      r.particle_steps > 0 ? static_cast<double>(r.particle_steps) : static_cast<double>(r.particles) * static_cast<double>(r.steps);
  return particle_steps > 0 ? r.wall_s * 1e9 / particle_steps : 0.0;
}

std::string speed_text(const RunRecord &r) {
  if (r.particles <= 0 && r.particle_steps <= 0) return "no particles";
  if (r.steps <= 0) return "no steps";
  return fmt::format("{:.4g} ns per particle-step", ns_per_particle_step(r));
}

}  // namespace tribo
