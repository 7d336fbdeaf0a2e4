// The scenario as the simulation sees it: typed, SI, defaults filled, names
// resolved to indices. Built from a TOML file that the schema validated.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/vec3.hpp"
#include "laws/contact_model.hpp"
#include "scenario/flow_spec.hpp"

namespace tribo {

struct MaterialSpec {
  std::string name;
  double density = 0;                    // kg/m^3
  double youngs_modulus = 0;             // Pa, real
  double mechanical_youngs_modulus = 0;  // Pa, used by the contact forces
  double poisson_ratio = 0;
  double work_function = 0;              // V (Phi / e)
  double work_function_spread = 0;       // V, standard deviation per particle
  std::optional<double> charge_relaxation_time;  // s
};


struct PairOverride {
  int a = 0, b = 0;  // material indices
  std::optional<double> restitution, friction, rolling_friction;
};

struct ContactSpec {
  ContactModel model = ContactModel::HertzMindlin;
  double restitution = 0.8, friction = 0.5, rolling_friction = 0.0;
  std::optional<double> stiffness;  // N/m, linear model
  double tangential_stiffness_ratio = 2.0 / 7.0;
  std::vector<PairOverride> pairs;
};

struct VibrationTerm {
  Vec3 direction{0, 0, 1};
  double amplitude = 0, frequency = 0, phase = 0;  // m, Hz, rad
};

enum class WallElectrical { Grounded, Insulating, Inert };

struct PotentialSpec {
  enum class Waveform { Constant, Sine, Ramp } waveform = Waveform::Constant;
  double offset = 0, amplitude = 0, frequency = 0, phase = 0, rate = 0;  // V, V, Hz, rad, V/s
};

struct ElectrodeSpec {
  int axis = 2, side = 1;  // face: x- is (0, 0), z+ is (2, 1)
  PotentialSpec potential;
};

enum class FieldSolverKind { None, Direct, Mesh };

struct ContainerSpec {
  Vec3 size, origin;
  bool open_top = true;
  bool periodic[3] = {false, false, false};
  int material = 0;
  WallElectrical electrical = WallElectrical::Grounded;
  WallElectrical side_electrical = WallElectrical::Grounded;
  std::vector<VibrationTerm> vibration;
};

struct WallSpec {
  std::string name;
  Vec3 point, normal;
  int material = 0;
  bool moves_with_container = false;
  std::optional<WallElectrical> electrical;
};

struct RadiusDistribution {
  enum class Kind { Fixed, Uniform, Normal, LogNormal } kind = Kind::Fixed;
  double mean = 0, std = 0, min = 0, max = 0;  // m

  // The part of the untruncated distribution inside [min, max] (1 for fixed and uniform).
  double window_mass() const;
  // A radius of the truncated normal or log-normal from u in [0, 1), by its inverse
  // distribution function: exact however narrow the window (src/scenario/distribution.cpp).
  double draw_in_window(double u) const;

  // the normal behind it (in log r for a log-normal) and the window in its terms
  struct Latent { double mu, sigma, lo, hi; };
  Latent latent() const;
};

struct SpeciesSpec {
  std::string name;
  int material = 0;
  std::optional<std::int64_t> count;
  std::optional<double> mass;  // kg
  RadiusDistribution radius;
  double initial_charge = 0;      // C
  double initial_charge_std = 0;  // C
};

struct ChargingSpec {
  bool enabled = false;
  double cutoff = 5e-7;  // m
  bool geometric_area = false;
  enum class Transfer { Growing, NewArea, Reversible } transfer = Transfer::Growing;
  enum class Correction { Impact, Static, None } correction = Correction::Impact;
  double speedup = 1.0;
};

// Still or uniformly moving air around the granules (no coupling back): its drag, and buoyancy.
struct AirSpec {
  bool drag = false;
  double density = 1.2;       // kg/m^3
  double viscosity = 1.8e-5;  // Pa s
  Vec3 velocity;              // m/s
  bool buoyancy = false;
};

struct Scenario {
  // simulation
  double duration = 1.0;
  std::optional<std::int64_t> steps;
  std::optional<double> dt;
  std::uint64_t seed = 42;
  double gravity = 9.81;
  int threads = 0;
  double max_overlap = 0.1;
  std::optional<double> expected_speed;
  std::optional<double> skin;
  std::int64_t rebalance_every = 1000;  // steps, under MPI

  std::vector<MaterialSpec> materials;
  ContactSpec contact;
  ContainerSpec container;
  std::vector<WallSpec> walls;
  std::vector<SpeciesSpec> species;
  ChargingSpec charging;
  AirSpec air;
  std::vector<FeederSpec> feeders;
  std::vector<OutletSpec> outlets;
  std::vector<BinSpec> bins;
  Vec3 uniform_field;  // V/m
  FieldSolverKind field_solver = FieldSolverKind::None;
  bool field_images = true;
  std::optional<int> image_order;  // unset: chosen from field_accuracy (field/image_order.hpp)
  std::optional<int> field_update_interval;  // unset: refreshed when due (field/refresh_criterion.hpp)
  int short_range_interval = 0;  // mesh: refresh the erfc part alone every this many steps (0: with the whole field)
  double field_accuracy = 1e-4;
  double field_cutoff = 0;  // m; 0: chosen from the particle size
  std::optional<double> field_padding;  // m
  double grid_spacing = 1.0;            // times the spacing chosen from accuracy and order
  int field_order = 7;                  // B-spline assignment order
  std::vector<ElectrodeSpec> electrodes;

  // placement
  std::filesystem::path from_csv;
  double settle = 0, initial_speed = 0;  // settle: the longest settling time (s)
  double settle_rest_energy = 1e-5;      // at rest below this mean kinetic energy per m g d
  double settle_window = 0.02;           // s, for this long
  std::optional<double> settle_dt;       // s, settling's step (unset: chosen, TimeStepReport::settle_dt)
  double settle_quench = 0.002;          // s, motion's decay time once the settling bed has fallen (0: none)

  // output
  double series_every = 0.007, snapshot_every = 0.1, particles_csv_every = 0.1;
  int histogram_bins = 40;
  double checkpoint_every = 600;  // s of wall-clock time

  // where it came from
  std::string source_file;
  toml::table resolved;                        // every key, SI, defaults filled
  std::map<std::string, SourcePlace> places;  // "species[1].radius" -> file:line:col

  SourcePlace place_of(const std::string &display_path) const;
  // grains enter or leave during the run (feeders or outlets)
  bool open_flow() const { return !feeders.empty() || !outlets.empty(); }
  int material_index(const std::string &name, const std::string &display_path) const;
};

// Loads and validates a scenario. `overrides` are "key=value" strings (--set).
Scenario load_scenario(const std::filesystem::path &file, const std::vector<std::string> &overrides = {});
// The same from text, for tests; `name` stands for the file name in messages.
Scenario parse_scenario(std::string_view text, const std::string &name,
                        const std::vector<std::string> &overrides = {});
// The same from a document already parsed (the Python module's, built from a dict).
Scenario parse_scenario(toml::table doc, const std::string &name, const std::vector<std::string> &overrides = {});
// The resolved table as TOML, each float in the shortest form that reads back to
// the same double (toml++ prints 17 digits: 0.80000000000000004 for 0.8).
std::string resolved_toml(const Scenario &sc);

}  // namespace tribo
