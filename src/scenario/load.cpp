// Builds the typed Scenario from the resolved (validated, SI) table and checks
// what the schema cannot: names that must exist, keys that exclude each other.
#include <fmt/format.h>

#include "laws/registry.hpp"
#include "core/constants.hpp"
#include "scenario/input_file.hpp"
#include "scenario/load_flow.hpp"
#include "scenario/resolved_read.hpp"
#include "scenario/names.hpp"
#include "scenario/scenario.hpp"
#include "scenario/validate.hpp"

namespace tribo {
namespace {

using namespace resolved;

WallElectrical electrical(const std::string &kind) {
  return kind == "grounded" ? WallElectrical::Grounded : kind == "insulating" ? WallElectrical::Insulating : WallElectrical::Inert;
}

Scenario build(Validated v, const std::string &file) {
  Scenario sc;
  sc.source_file = file;
  sc.places = std::move(v.places);
  sc.resolved = std::move(v.resolved);
  const toml::table &r = sc.resolved;

  const auto &sim = sub(r, "simulation");
  sc.duration = num(sim, "duration");
  sc.steps = sim["steps"].value<std::int64_t>();
  sc.dt = opt_num(sim, "dt");
  sc.seed = static_cast<std::uint64_t>(sim["seed"].value<std::int64_t>().value());
  sc.gravity = num(sim, "gravity");
  sc.threads = static_cast<int>(sim["threads"].value<std::int64_t>().value());
  sc.max_overlap = num(sim, "max_overlap");
  sc.expected_speed = opt_num(sim, "expected_speed");
  sc.skin = opt_num(sub(r, "neighbor"), "skin");
  sc.rebalance_every = sub(r, "neighbor")["rebalance_every"].value<std::int64_t>().value();

  each(r, "material", [&](const toml::table &m, std::size_t) {
    MaterialSpec mat;
    mat.name = str(m, "name");
    mat.density = num(m, "density");
    mat.youngs_modulus = num(m, "youngs_modulus");
    mat.mechanical_youngs_modulus = opt_num(m, "mechanical_youngs_modulus").value_or(mat.youngs_modulus);
    mat.poisson_ratio = num(m, "poisson_ratio");
    mat.work_function = num(m, "work_function") / kElementaryCharge;
    mat.work_function_spread = num(m, "work_function_spread") / kElementaryCharge;
    mat.charge_relaxation_time = opt_num(m, "charge_relaxation_time");
    sc.materials.push_back(mat);
  });

  check_names(sc);  // materials now; species and walls once read
  const auto &c = sub(r, "contact");
  const ContactLawInfo *law = find_contact_law(str(c, "model"));  // (the schema took only the table's names)
  if (!law) throw Error("bug: contact.model is none of the laws", sc.place_of("contact.model"), "contact.model");
  sc.contact.model = law->model;
  sc.contact.restitution = num(c, "restitution");
  sc.contact.friction = num(c, "friction");
  sc.contact.rolling_friction = num(c, "rolling_friction");
  sc.contact.stiffness = opt_num(c, "stiffness");
  sc.contact.tangential_stiffness_ratio = num(c, "tangential_stiffness_ratio");
  for (const LawParameter &key : law->parameters)
    if (!r.at_path(key.key))
      throw Error(fmt::format("contact.model = \"{}\" needs {} ({})", law->name, key.key, key.unit),
                  sc.place_of("contact.model"), std::string(key.key));
  each(c, "pair", [&](const toml::table &p, std::size_t i) {
    const std::string disp = fmt::format("contact.pair[{}].materials", i);
    const auto &names = *p["materials"].as_array();
    if (names.size() != 2) throw Error("'materials' wants two material names", sc.place_of(disp), disp);
    PairOverride po;
    po.a = sc.material_index(names[0].value<std::string>().value(), disp);
    po.b = sc.material_index(names[1].value<std::string>().value(), disp);
    po.restitution = opt_num(p, "restitution");
    po.friction = opt_num(p, "friction");
    po.rolling_friction = opt_num(p, "rolling_friction");
    sc.contact.pairs.push_back(po);
  });

  const auto &box = sub(r, "container");
  sc.container.size = vec(box, "size");
  sc.container.origin = vec(box, "origin");
  sc.container.open_top = box["open_top"].value<bool>().value();
  for (const auto &d : *box["periodic"].as_array())
    sc.container.periodic[d.value<std::string>().value() == "x" ? 0 : 1] = true;
  sc.container.material = sc.material_index(str(box, "material"), "container.material");
  sc.container.electrical = electrical(str(box, "electrical"));
  sc.container.side_electrical = box["side_electrical"] ? electrical(str(box, "side_electrical")) : sc.container.electrical;
  each(box, "vibration", [&](const toml::table &t, std::size_t i) {
    VibrationTerm term;
    term.direction = vec(t, "direction");
    const double len = norm(term.direction);
    if (len == 0)
      throw Error("a vibration direction must not be zero",
                  sc.place_of(fmt::format("container.vibration[{}].direction", i)), "direction");
    term.direction *= 1.0 / len;
    term.amplitude = num(t, "amplitude");
    term.frequency = num(t, "frequency");
    term.phase = num(t, "phase");
    sc.container.vibration.push_back(term);
  });

  each(r, "wall", [&](const toml::table &t, std::size_t i) {
    WallSpec w;
    w.name = str(t, "name");
    w.point = vec(t, "point");
    w.normal = vec(t, "normal");
    const double len = norm(w.normal);
    if (len == 0)
      throw Error("a wall normal must not be zero", sc.place_of(fmt::format("wall[{}].normal", i)), "normal");
    w.normal *= 1.0 / len;
    w.material = sc.material_index(str(t, "material"), fmt::format("wall[{}].material", i));
    w.moves_with_container = t["moves_with_container"].value<bool>().value();
    if (auto el = t["electrical"].value<std::string>()) w.electrical = electrical(*el);
    sc.walls.push_back(w);
  });

  each(r, "species", [&](const toml::table &t, std::size_t i) {
    SpeciesSpec s;
    s.name = str(t, "name");
    s.material = sc.material_index(str(t, "material"), fmt::format("species[{}].material", i));
    s.count = t["count"].value<std::int64_t>();
    s.mass = opt_num(t, "mass");
    const std::string disp = fmt::format("species[{}]", i);
    // a bed from a file, or grains that only feeders bring, need neither
    const bool placed_elsewhere = r["placement"]["from_csv"] || r["feeder"];
    if (s.count.has_value() == s.mass.has_value() && !placed_elsewhere)
      throw Error(fmt::format("species '{}' wants either 'count' or 'mass'", s.name), sc.place_of(disp), disp);
    const auto &rd = sub(t, "radius");
    const std::string kind = str(rd, "distribution");
    using RK = RadiusDistribution::Kind;
    s.radius.kind = kind == "fixed" ? RK::Fixed : kind == "uniform" ? RK::Uniform : kind == "normal" ? RK::Normal : RK::LogNormal;
    s.radius.mean = num(rd, "mean");
    s.radius.std = num(rd, "std");
    s.radius.min = num(rd, "min");
    s.radius.max = num(rd, "max");
    s.initial_charge = num(t, "initial_charge");
    s.initial_charge_std = num(t, "initial_charge_std");
    sc.species.push_back(s);
  });

  check_names(sc);
  const auto &pl = sub(r, "placement");
  if (auto csv = pl["from_csv"].value<std::string>()) {
    std::filesystem::path p(*csv);
    if (p.is_relative() && file.find('/') != std::string::npos && !std::filesystem::exists(p))
      p = std::filesystem::path(file).parent_path() / p;
    sc.from_csv = p;
  }
  sc.settle = num(pl, "settle");
  sc.settle_rest_energy = num(pl, "settle_rest_energy");
  sc.settle_window = num(pl, "settle_window");
  sc.settle_dt = opt_num(pl, "settle_dt");
  sc.settle_quench = num(pl, "settle_quench");
  sc.initial_speed = num(pl, "initial_speed");

  const auto &ch = sub(r, "charging");
  sc.charging.enabled = ch["enabled"].value<bool>().value();
  sc.charging.cutoff = num(ch, "cutoff_distance");
  sc.charging.geometric_area = str(ch, "contact_area") == "geometric";
  const std::string rule = str(ch, "transfer");
  using T = ChargingSpec::Transfer;
  sc.charging.transfer = rule == "growing" ? T::Growing : rule == "new-area" ? T::NewArea : T::Reversible;
  const std::string corr = str(ch, "area_correction");
  using C = ChargingSpec::Correction;
  sc.charging.correction = corr == "impact" ? C::Impact : corr == "static" ? C::Static : C::None;
  sc.charging.speedup = num(ch, "speedup");
  const auto &air = sub(r, "air");
  sc.air.drag = air["drag"].value<bool>().value();
  sc.air.density = num(air, "density");
  sc.air.viscosity = num(air, "viscosity");
  sc.air.velocity = vec(air, "velocity");
  sc.air.buoyancy = air["buoyancy"].value<bool>().value();
  const auto &fld = sub(r, "field");
  sc.uniform_field = vec(fld, "uniform");
  const std::string solver = str(fld, "solver");
  sc.field_solver = solver == "direct" ? FieldSolverKind::Direct : solver == "mesh" ? FieldSolverKind::Mesh : FieldSolverKind::None;
  sc.field_accuracy = num(fld, "accuracy");
  sc.field_cutoff = num(fld, "cutoff");
  sc.field_padding = opt_num(fld, "padding");
  sc.grid_spacing = num(fld, "grid_spacing");
  sc.field_order = static_cast<int>(fld["order"].value<std::int64_t>().value());
  sc.field_images = fld["images"].value<bool>().value();
  if (const auto order = fld["image_order"].value<std::int64_t>()) sc.image_order = static_cast<int>(*order);
  if (const auto every = fld["update_interval"].value<std::int64_t>()) sc.field_update_interval = static_cast<int>(*every);
  sc.short_range_interval = static_cast<int>(fld["short_range_interval"].value<std::int64_t>().value());
  each(fld, "electrode", [&](const toml::table &t, std::size_t i) {
    ElectrodeSpec e;
    const std::string face = str(t, "face");
    e.axis = face[0] - 'x';
    e.side = face[1] == '+' ? 1 : 0;
    for (const auto &other : sc.electrodes)
      if (other.axis == e.axis && other.side == e.side)
        throw Error(fmt::format("face {} has two electrodes", face), sc.place_of(fmt::format("field.electrode[{}].face", i)),
                    "field.electrode.face");
    const auto &pot = sub(t, "potential");
    const std::string wave = str(pot, "waveform");
    using W = PotentialSpec::Waveform;
    e.potential.waveform = wave == "sine" ? W::Sine : wave == "ramp" ? W::Ramp : W::Constant;
    e.potential.offset = num(pot, "offset");
    e.potential.amplitude = num(pot, "amplitude");
    e.potential.frequency = num(pot, "frequency");
    e.potential.phase = num(pot, "phase");
    e.potential.rate = num(pot, "rate");
    sc.electrodes.push_back(e);
  });

  read_flow(sc);
  const auto &out = sub(r, "output");
  sc.series_every = num(out, "series_every");
  sc.snapshot_every = num(out, "snapshot_every");
  sc.particles_csv_every = num(out, "particles_csv_every");
  sc.histogram_bins = static_cast<int>(out["histogram_bins"].value<std::int64_t>().value());
  sc.checkpoint_every = num(out, "checkpoint_every");
  return sc;
}

Scenario parse_document(toml::table doc, const std::string &name, const std::vector<std::string> &overrides) {
  std::map<std::string, SourcePlace> overridden;
  for (const auto &o : overrides) {
    const std::string display = apply_override(doc, o);
    overridden[display] = SourcePlace{fmt::format("--set {}", brief(o))};
  }
  return build(validate_scenario(doc, name, overridden), name);
}

toml::table parse_toml(std::string_view text, const std::string &name) {
  check_nesting(text, name);
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error &e) {
    const auto &src = e.source();
    throw Error(fmt::format("not valid TOML: {}", brief(e.description(), 200)),
                SourcePlace{name, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column)});
  }
}

}  // namespace

SourcePlace Scenario::place_of(const std::string &display_path) const {
  if (auto it = places.find(display_path); it != places.end()) return it->second;
  return SourcePlace{source_file};
}

int Scenario::material_index(const std::string &name, const std::string &display_path) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return static_cast<int>(i);
  std::string known;
  for (const auto &m : materials) known += (known.empty() ? "'" : ", '") + m.name + "'";
  throw Error(fmt::format("no material named '{}' (known: {})", brief(name), known), place_of(display_path), display_path);
}

Scenario parse_scenario(std::string_view text, const std::string &name, const std::vector<std::string> &overrides) {
  return parse_document(parse_toml(text, name), name, overrides);
}

Scenario parse_scenario(toml::table doc, const std::string &name, const std::vector<std::string> &overrides) {
  return parse_document(std::move(doc), name, overrides);
}

Scenario load_scenario(const std::filesystem::path &file, const std::vector<std::string> &overrides) {
  const std::string text = read_input(file, kMaxScenarioBytes, "the scenario file");
  return parse_document(parse_toml(text, file.string()), file.string(), overrides);
}

}  // namespace tribo
