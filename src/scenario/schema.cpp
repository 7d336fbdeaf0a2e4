#include "scenario/schema.hpp"

#include "laws/registry.hpp"

namespace tribo {
namespace {

using K = KeyType;

// key, type, dimension, default, required, min, max, choices, help
const KeySpec kSchema[] = {
    // simulation
    {"simulation.duration", K::Quantity, "time", "1.0", false, 0, 1e7, "",
     "Simulated time after settling."},
    {"simulation.steps", K::Integer, "", "", false, 1, 1e12, "",
     "Number of steps to run; overrides duration when given."},
    {"simulation.dt", K::Quantity, "time", "", false, 1e-12, 1, "",
     "Time step. Omit to take 0.2 of the Rayleigh time."},
    {"simulation.seed", K::Integer, "", "42", false, 0, 9.2e18, "",
     "Seed of the random generator (placement, size distributions)."},
    {"simulation.gravity", K::Quantity, "acceleration", "9.81", false, 0, 1e4, "",
     "Gravity, acting along -z."},
    {"simulation.threads", K::Integer, "", "0", false, 0, 4096, "",
     "OpenMP threads; 0 takes all cores (under MPI, shared between the ranks on a machine). Results do not depend on it."},
    {"simulation.max_overlap", K::Quantity, "dimensionless", "0.1", false, 1e-6, 0.9, "",
     "Largest overlap, as a fraction of the smaller radius, before the run stops as unstable."},
    {"simulation.expected_speed", K::Quantity, "velocity", "", false, 0, 1e4, "",
     "Largest impact speed expected, for the contact-time check. Default: the larger of "
     "twice the container's peak speed and the free-fall speed over the container height."},
    // neighbour search
    {"neighbor.skin", K::Quantity, "length", "", false, 0, 1, "",
     "Verlet skin: the list holds pairs closer than r_i + r_j + skin and is rebuilt when a "
     "particle moved skin/2. Default: 0.1 of the smallest diameter."},
    {"neighbor.rebalance_every", K::Integer, "", "1000", false, 1, 1e12, "",
     "Under MPI: the regions of the ranks are cut anew (recursive bisection of the particles) at the "
     "first neighbour-list build after this many steps. Results do not depend on it."},
    // materials
    {"material", K::TableArray, "", "", true, 0, 0, "", "A material; one [[material]] each."},
    {"material[].name", K::String, "", "", true, 0, 0, "", "Name used by species and walls."},
    {"material[].density", K::Quantity, "density", "", true, 1e-3, 1e6, "", "Density."},
    {"material[].youngs_modulus", K::Quantity, "pressure", "", true, 1e3, 1e13, "",
     "Real Young's modulus (used for the charging contact area)."},
    {"material[].mechanical_youngs_modulus", K::Quantity, "pressure", "", false, 1e3, 1e13, "",
     "Softened modulus used by the contact forces, for larger steps. Default: the real one."},
    {"material[].poisson_ratio", K::Quantity, "dimensionless", "", true, -0.99, 0.4999, "",
     "Poisson ratio."},
    {"material[].work_function", K::Quantity, "energy", "\"4.5 eV\"", false, 0, 2e-18, "",
     "Work function Phi (charging); electrons go to the higher one."},
    {"material[].work_function_spread", K::Quantity, "energy", "0.0", false, 0, 2e-18, "",
     "Standard deviation of a per-particle normal spread of the work function (seeded), so that "
     "grains of one material charge each other."},
    {"material[].charge_relaxation_time", K::Quantity, "time", "", false, 1e-9, 1e12, "",
     "Charge relaxation time (humidity): q decays as exp(-t / tau) to ground. Default: none."},
    // contact
    {"contact.model", K::Choice, "", "\"hertz-mindlin\"", false, 0, 0, kContactLawChoices,
     "Contact law: Hertz-Mindlin with history, or a linear spring-dashpot."},
    {"contact.restitution", K::Quantity, "dimensionless", "0.8", false, 0.01, 1.0, "",
     "Coefficient of normal restitution; the damping is calibrated so a collision shows it."},
    {"contact.friction", K::Quantity, "dimensionless", "0.5", false, 0, 100, "",
     "Coulomb friction coefficient."},
    {"contact.rolling_friction", K::Quantity, "dimensionless", "0.0", false, 0, 10, "",
     "Rolling resistance coefficient (constant torque mu_r R* |F_n|)."},
    {"contact.stiffness", K::Quantity, "stiffness", "", false, 1e-6, 1e15, "",
     "Normal spring constant of the linear model (required with model = \"linear\")."},
    {"contact.tangential_stiffness_ratio", K::Quantity, "dimensionless", "0.2857142857142857",
     false, 0, 10, "", "k_t / k_n of the linear model (2/7 by default)."},
    {"contact.pair", K::TableArray, "", "", false, 0, 0, "",
     "Overrides for one pair of materials."},
    {"contact.pair[].materials", K::Strings, "", "", true, 0, 0, "", "The two material names."},
    {"contact.pair[].restitution", K::Quantity, "dimensionless", "", false, 0.01, 1.0, "",
     "Restitution of this pair."},
    {"contact.pair[].friction", K::Quantity, "dimensionless", "", false, 0, 100, "",
     "Friction of this pair."},
    {"contact.pair[].rolling_friction", K::Quantity, "dimensionless", "", false, 0, 10, "",
     "Rolling friction of this pair."},
    // container
    {"container.shape", K::Choice, "", "\"box\"", false, 0, 0, "box", "Container shape."},
    {"container.size", K::Vector, "length", "", true, 1e-6, 1e3, "",
     "Inner size of the box along x, y, z."},
    {"container.origin", K::Vector, "length", "[0.0, 0.0, 0.0]", false, -1e3, 1e3, "",
     "Position of the box's lower corner (at rest)."},
    {"container.open_top", K::Boolean, "", "true", false, 0, 0, "", "No wall at the top."},
    {"container.periodic", K::Strings, "", "[]", false, 0, 0, "x|y",
     "Directions that are periodic instead of walled: a subset of [\"x\", \"y\"]."},
    {"container.material", K::String, "", "", true, 0, 0, "", "Material of the walls."},
    {"container.electrical", K::Choice, "", "\"grounded\"", false, 0, 0,
     "grounded|insulating|inert", "Electrical kind of the walls: grounded conductors (charge passes to "
     "ground; images in the field), insulators, or inert (exchange no charge)."},
    {"container.side_electrical", K::Choice, "", "", false, 0, 0, "grounded|insulating|inert",
     "Electrical kind of the side faces (x-, x+, y-, y+). Default: container.electrical."},
    {"container.vibration", K::TableArray, "", "", false, 0, 0, "",
     "A sinusoidal motion of the whole container; several add up."},
    {"container.vibration[].direction", K::Vector, "dimensionless", "[0.0, 0.0, 1.0]", false,
     -1e6, 1e6, "", "Direction of the motion (normalised)."},
    {"container.vibration[].amplitude", K::Quantity, "length", "", true, 0, 10, "",
     "Amplitude A of p(t) = A e sin(2 pi f t + phase)."},
    {"container.vibration[].frequency", K::Quantity, "frequency", "", true, 0, 1e6, "",
     "Frequency f."},
    {"container.vibration[].phase", K::Quantity, "angle", "0.0", false, -1e3, 1e3, "",
     "Phase (a plain number is radians)."},
    // free walls
    {"wall", K::TableArray, "", "", false, 0, 0, "", "A free plane wall."},
    {"wall[].name", K::String, "", "", true, 0, 0, "", "Name, used in the series columns."},
    {"wall[].point", K::Vector, "length", "", true, -1e3, 1e3, "", "A point on the plane."},
    {"wall[].normal", K::Vector, "dimensionless", "", true, -1e6, 1e6, "",
     "Normal pointing to the side where the particles are."},
    {"wall[].material", K::String, "", "", true, 0, 0, "", "Material."},
    {"wall[].moves_with_container", K::Boolean, "", "false", false, 0, 0, "",
     "Whether the container's vibration moves this wall too."},
    {"wall[].electrical", K::Choice, "", "", false, 0, 0, "grounded|insulating|inert",
     "Electrical kind of this wall. Default: the container's."},
    // species
    {"species", K::TableArray, "", "", true, 0, 0, "", "A kind of particle."},
    {"species[].name", K::String, "", "", true, 0, 0, "", "Name in the outputs."},
    {"species[].material", K::String, "", "", true, 0, 0, "", "Material name."},
    {"species[].count", K::Integer, "", "", false, 0, 1e9, "",
     "Number of particles (give count or mass)."},
    {"species[].mass", K::Quantity, "mass", "", false, 0, 1e6, "",
     "Target total mass instead of a count."},
    {"species[].radius", K::Distribution, "length", "", true, 1e-7, 1, "",
     "Radius, or { distribution = \"fixed|uniform|normal|lognormal\", mean, std, min, max } "
     "(normal and lognormal are truncated to [min, max])."},
    {"species[].initial_charge", K::Quantity, "charge", "0.0", false, -1, 1, "",
     "Mean charge of a particle at time zero."},
    {"species[].initial_charge_std", K::Quantity, "charge", "0.0", false, 0, 1, "",
     "Standard deviation of the initial charge (normal, seeded)."},
    // placement
    {"placement.region", K::Choice, "", "\"container\"", false, 0, 0, "container",
     "Where particles are placed: the container, filled from the floor up."},
    {"placement.from_csv", K::String, "", "", false, 0, 0, "",
     "Load particles from a CSV (id,x,y,z,vx,vy,vz,radius,species,charge; wx,wy,wz optional, other columns "
     "such as a run's time_s ignored) "
     "instead of placing them; the species column is an index or a name. The ids may come in any order "
     "and stay the particles' ids in every output; inside, the particles are numbered slice by slice like "
     "placed ones (what the threads share and how far neighbours lie in memory depend on it)."},
    {"placement.settle", K::Quantity, "time", "0.0", false, 0, 1e4, "",
     "Longest time to let the bed settle, container at rest and no charge exchanged, before time zero "
     "(0: no settling). Settling ends earlier once the bed is at rest (settle_rest_energy); the run "
     "prints how it ended and run.json records it under \"settling\"."},
    {"placement.settle_rest_energy", K::Quantity, "dimensionless", "1e-5", false, 0, 1, "",
     "The bed is at rest when the grains' mean kinetic energy (translational and rotational), each in units "
     "of its own m g d (weight times diameter; g = 9.81 m/s^2 without gravity), stays below this for "
     "settle_window. 1e-5 is a speed of about 0.8 mm/s for 3 mm grains. 0: settle for the whole settle time."},
    {"placement.settle_window", K::Quantity, "time", "0.02", false, 1e-6, 10, "",
     "How long the bed must stay at rest to count as settled (checked every tenth of it)."},
    {"placement.settle_dt", K::Quantity, "time", "", false, 1e-12, 1, "",
     "Time step while settling. Default: the largest step within 0.4 Rayleigh times that resolves a contact at "
     "simulation.expected_speed in 12 steps, never below simulation.dt (settling's collisions are slower than "
     "the run's). The run's own step applies from time zero."},
    {"placement.settle_quench", K::Quantity, "time", "0.002", false, 0, 1e3, "",
     "Once the settling bed has fallen (its mean kinetic energy below 100 settle_rest_energy), each grain's "
     "velocity and spin decay with this time (a force -m v / tau, a torque -I w / tau): the last grains that "
     "roll on the surface or spin about a contact's normal, which no contact law resists, stop. 0: none. "
     "None from time zero."},
    {"placement.initial_speed", K::Quantity, "velocity", "0.0", false, 0, 1e3, "",
     "Each velocity component is drawn uniformly in [-v, v]."},
    // charging
    {"charging.enabled", K::Boolean, "", "false", false, 0, 0, "", "Exchange charge at contacts."},
    {"charging.cutoff_distance", K::Quantity, "length", "5e-7", false, 1e-12, 1e-3, "",
     "Cut-off distance delta_c of charge transfer."},
    {"charging.contact_area", K::Choice, "", "\"hertz\"", false, 0, 0, "hertz|geometric",
     "Contact area: Hertz a^2 = R* delta, or the circle where the undeformed spheres intersect."},
    {"charging.transfer", K::Choice, "", "\"growing\"", false, 0, 0, "growing|new-area|reversible",
     "Which area changes exchange charge: growth only; only area beyond the contact's largest so far; "
     "or growth and shrinkage (the seed's eq. 2 read literally)."},
    {"charging.area_correction", K::Choice, "", "\"impact\"", false, 0, 0, "impact|static|none",
     "With a softened mechanical modulus: scale the charging area to the real modulus as at a "
     "given impact speed (a ~ E^-1/5) or a given load (a ~ E^-1/3), or not at all."},
    {"charging.speedup", K::Quantity, "dimensionless", "1.0", false, 1e-6, 1e9, "",
     "Multiplies every exchanged charge, to reach saturation in fewer collisions; reported with the results."},
    // field
    {"field.solver", K::Choice, "", "\"none\"", false, 0, 0, "none|direct|mesh",
     "Field of the granules' charges: none (only electrodes, the uniform field, the pair's own charges "
     "and wall images act at contacts); direct (exact pairwise sum with images, O(N^2), the reference); "
     "mesh (particle-particle particle-mesh with the box's boundary conditions, O(N log N))."},
    {"field.accuracy", K::Quantity, "dimensionless", "1e-4", false, 1e-10, 0.1, "",
     "Relative rms field error the solvers aim at: the mesh's splitting, grid and padding, the direct sum's "
     "image order."},
    {"field.cutoff", K::Quantity, "length", "0.0", false, 0, 10, "",
     "Short-range cut-off of the mesh solver; 0 chooses the one of 5 to 16 largest radii that makes an evaluation cheapest (the accuracy does not depend on it)."},
    {"field.padding", K::Quantity, "length", "", false, 0, 100, "",
     "How far the mesh moves open or insulating faces out, grounding them there. Unset, with no axis periodic "
     "and none between two conducting faces, the mesh solves those faces in free space instead; else the "
     "default comes from field.accuracy and the decay length of the confined field (between two conducting "
     "faces, or the longer period when x and y are periodic), or is the box's largest extent when none confine."},
    {"field.grid_spacing", K::Quantity, "dimensionless", "1.0", false, 0.2, 3, "",
     "Multiplies the mesh spacing chosen from field.accuracy and field.order (about 0.6 / alpha at "
     "order 7 and accuracy 1e-4, alpha = sqrt(-ln accuracy) / cutoff)."},
    {"field.order", K::Integer, "", "7", false, 2, 8, "",
     "Charge assignment order of the mesh: B-splines over this many nodes per axis."},
    {"field.images", K::Boolean, "", "true", false, 0, 0, "",
     "Include the images of the grounded container faces and electrodes in the field."},
    {"field.image_order", K::Integer, "", "", false, 0, 200, "",
     "direct: reflections of each charge across the conducting planes (1: one image per plane). Unset: the "
     "lowest order whose estimated relative rms field error is within field.accuracy, up to 16; `check` "
     "prints the order and the error it gives."},
    {"field.update_interval", K::Integer, "", "", false, 1, 1e6, "",
     "Steps between refreshes of the granules' field (the pair's own term at contacts is evaluated every step). "
     "Unset: the field is refreshed once a particle has moved, or the charges have changed, as far as keeps the "
     "stale field within field.accuracy (10 field.accuracy added, docs/model.md); `check` prints the limits."},
    {"field.short_range_interval", K::Integer, "", "0", false, 0, 1e6, "",
     "mesh: steps between refreshes of the field's short-range (erfc) part alone, on top of the smooth part "
     "kept from the last whole refresh; 1 refreshes it every step. 0: only with the whole field."},
    {"field.electrode", K::TableArray, "", "", false, 0, 0, "", "A face of the box held at a potential."},
    {"field.electrode[].face", K::Choice, "", "", true, 0, 0, "x-|x+|y-|y+|z-|z+", "Which face of the box."},
    {"field.electrode[].potential", K::Waveform, "voltage", "", true, -1e8, 1e8, "",
     "Potential: a voltage (\"10 kV\"), or { waveform = \"sine\", amplitude, frequency, phase, offset } or "
     "{ waveform = \"ramp\", offset, rate } (rate in V/s, a plain number)."},
    {"field.uniform", K::Vector, "electric field", "[0.0, 0.0, 0.0]", false, -1e9, 1e9, "",
     "A uniform external field; it acts on every charge (q E) and at every contact."},
    // air
    {"air.drag", K::Boolean, "", "false", false, 0, 0, "",
     "Drag of the air on each granule, Schiller-Naumann: F = 1/2 rho C_d pi r^2 |u - v| (u - v), "
     "C_d = 24/Re (1 + 0.15 Re^0.687) below Re = 1000 and 0.44 above, Re = rho |u - v| 2r / mu."},
    {"air.density", K::Quantity, "density", "1.2", false, 0, 1e4, "", "Density of the air (rho)."},
    {"air.viscosity", K::Quantity, "viscosity", "1.8e-5", false, 1e-9, 1e3, "", "Dynamic viscosity of the air (mu)."},
    {"air.velocity", K::Vector, "velocity", "[0.0, 0.0, 0.0]", false, -1e3, 1e3, "",
     "The air's velocity u, uniform (still air by default)."},
    {"air.buoyancy", K::Boolean, "", "false", false, 0, 0, "",
     "Buoyancy too: rho V g upwards on each granule (with air.drag)."},
    // feeders, outlets and bins (src/flow/)
    {"feeder", K::TableArray, "", "", false, 0, 0, "",
     "Grains entering during the run through an inlet box; one [[feeder]] each."},
    {"feeder[].name", K::String, "", "", false, 0, 0, "", "Name in the outputs. Default: feeder0, feeder1, ..."},
    {"feeder[].from", K::String, "", "", false, 0, 0, "",
     "A particles CSV, as a run writes (particles/NNNNNN.csv), or a completed run's folder (its final state): each "
     "grain keeps its species, radius, charge and spin; its position and velocity are the feeder's. The chain from a "
     "charger to a separator. A path relative to the working directory, else to the scenario's folder. Give `from` "
     "or `species`."},
    {"feeder[].order", K::Choice, "", "\"file\"", false, 0, 0, "file|random",
     "The file's grains in its row order, or in a seeded random order (each grain once)."},
    {"feeder[].species", K::String, "", "", false, 0, 0, "",
     "Grains of this species (its radius distribution) instead of a file, with charge_to_mass."},
    {"feeder[].rate", K::Quantity, "frequency", "", false, 0, 1e9, "",
     "Grains per second (\"200 Hz\"): by time t after start, floor(rate (t - start)) grains. Give rate or mass_rate."},
    {"feeder[].mass_rate", K::Quantity, "mass flow", "", false, 0, 1e6, "",
     "Mass per second (\"10 g/s\"): a grain is inserted while the mass fed is below mass_rate (t - start)."},
    {"feeder[].count", K::Integer, "", "", false, 0, 1e12, "",
     "At most this many grains. Default: a file's rows; no limit for a species."},
    {"feeder[].start", K::Quantity, "time", "0.0", false, 0, 1e7, "", "When the feeder starts (after settling)."},
    {"feeder[].every", K::Quantity, "time", "0.0", false, 0, 1e7, "",
     "Insert the grains due in batches, at start, start + every, ... (as LIGGGHTS' insert_every): fewer "
     "neighbour-list builds at high rates. 0: each grain at the step it is due."},
    {"feeder[].inlet_lo", K::Vector, "length", "", true, -1e3, 1e3, "",
     "Lower corner of the inlet box, inside the container; each grain's centre is drawn uniformly in it, "
     "again while the grain would overlap another grain or a wall (grains wait for room)."},
    {"feeder[].inlet_hi", K::Vector, "length", "", true, -1e3, 1e3, "", "Upper corner of the inlet box."},
    {"feeder[].velocity", K::Vector, "velocity", "[0.0, 0.0, 0.0]", false, -1e3, 1e3, "",
     "Mean velocity of an inserted grain."},
    {"feeder[].velocity_spread", K::Quantity, "velocity", "0.0", false, 0, 1e3, "",
     "Standard deviation of each velocity component (normal, seeded)."},
    {"feeder[].charge_to_mass", K::Quantity, "charge per mass", "0.0", false, -1, 1, "",
     "A species feeder: mean charge-to-mass ratio of its grains (\"5 nC/g\")."},
    {"feeder[].charge_to_mass_spread", K::Quantity, "charge per mass", "0.0", false, 0, 1, "",
     "A species feeder: standard deviation of q/m (normal, seeded)."},
    {"outlet", K::TableArray, "", "", false, 0, 0, "",
     "Where grains leave the run, each recorded in departures.csv: past a plane (below or above) or inside a box (lo, hi)."},
    {"outlet[].name", K::String, "", "", true, 0, 0, "", "Name in the outputs."},
    {"outlet[].axis", K::Choice, "", "\"z\"", false, 0, 0, "x|y|z", "A plane outlet: the axis it is normal to."},
    {"outlet[].below", K::Quantity, "length", "", false, -1e3, 1e3, "",
     "A plane outlet: a grain leaves once its centre is below this coordinate along axis."},
    {"outlet[].above", K::Quantity, "length", "", false, -1e3, 1e3, "",
     "A plane outlet: a grain leaves once its centre is above this coordinate."},
    {"outlet[].lo", K::Vector, "length", "", false, -1e3, 1e3, "",
     "A box outlet: its lower corner; a grain leaves once its centre is inside."},
    {"outlet[].hi", K::Vector, "length", "", false, -1e3, 1e3, "", "A box outlet: its upper corner."},
    {"bin", K::TableArray, "", "", false, 0, 0, "",
     "A named part of an outlet's leaving points, [from, to) along an axis: one product (bins.csv)."},
    {"bin[].name", K::String, "", "", true, 0, 0, "", "Name in bins.csv and summary.json."},
    {"bin[].outlet", K::String, "", "", false, 0, 0, "", "The outlet's name. Default: the only outlet."},
    {"bin[].axis", K::Choice, "", "\"x\"", false, 0, 0, "x|y|z",
     "Along which axis; the bins of one outlet share it, and a plane outlet's own axis is not one."},
    {"bin[].from", K::Quantity, "length", "", true, -1e3, 1e3, "", "Where the bin begins (included)."},
    {"bin[].to", K::Quantity, "length", "", true, -1e3, 1e3, "", "Where it ends (excluded)."},
    // output
    {"output.series_every", K::Quantity, "time", "0.007", false, 0, 1e7, "",
     "Interval of series.csv rows (0: none). Not a multiple or a small fraction of a vibration period, "
     "or the rows alias: check warns of it."},
    {"output.snapshot_every", K::Quantity, "time", "0.1", false, 0, 1e7, "",
     "Interval of ParaView snapshots (0: none)."},
    {"output.particles_csv_every", K::Quantity, "time", "0.1", false, 0, 1e7, "",
     "Interval of particles/NNNNNN.csv files (0: none)."},
    {"output.checkpoint_every", K::Quantity, "time", "600.0", false, 0, 1e7, "",
     "Wall-clock time between checkpoints (0: none; SIGINT and SIGTERM always write one)."},
    {"output.histogram_bins", K::Integer, "", "40", false, 1, 100000, "",
     "Bins of the charge histogram of each species, written at snapshot times."},
};

}  // namespace

std::span<const KeySpec> scenario_schema() { return kSchema; }

const KeySpec *find_key(std::string_view path) {
  for (const auto &k : kSchema)
    if (k.path == path) return &k;
  return nullptr;
}

}  // namespace tribo
