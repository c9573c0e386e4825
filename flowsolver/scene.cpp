#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <optional>
#include <sstream>

#include "rbc/units.hpp"
#include "run_size.hpp"

namespace rbc::flow {

const config::Schema& schema() {
  using namespace config;
  static const Schema s = [] {
    Schema s;
    auto real = [&](const char* k, double d, const char* unit, const char* help, Check c = positive()) {
      s.add({k, Type::real, d, unit, help, c, {}});
    };
    s.add({"geometry.type", Type::string, std::string("capillary"), "",
           "Wall geometry: the stenosed capillary (gmsh), the shear channel, or a closed surface file.", {},
           {"capillary", "channel", "surface"}});
    real("capillary.length", 57.2, "um", "Capillary length L (periodic along x).");
    real("capillary.inlet_diameter", 10.0, "um", "Inlet diameter d_i.");
    real("capillary.outlet_diameter", 10.0, "um", "Outlet diameter d_o.");
    real("capillary.constriction_diameter", 6.8, "um", "Constriction diameter d_c.");
    real("capillary.corner_radius", 3.2, "um", "Radius R of the arcs of each transition (R >= (d_i - d_c)/4).");
    real("capillary.narrow_length", 0.0, "um", "Length l of the straight narrow section.", non_negative());
    real("capillary.constriction_x", 30.0, "um", "x of the narrowest point (centre of the narrow section).", non_negative());
    real("capillary.mesh_size", 0.0, "um", "gmsh element size of the wall surface (0: dp).", non_negative());
    real("channel.length", 20.0, "um", "Shear channel: periodic length along the flow (x).");
    real("channel.height", 10.0, "um", "Shear channel: plate gap H (y).");
    real("channel.width", 10.0, "um", "Shear channel: periodic span (z).");
    s.add({"channel.plate_velocity", Type::real, 0.0, "m/s", "Plates at y = +-H/2 move at +-v along x.", {}, {}});
    s.add({"channel.shear_stress", Type::real, 0.0, "Pa",
           "S1: shear stress tau = 2 v mu_plasma / H; sets the plate speed v (0: use channel.plate_velocity).", {}, {}});
    s.add({"channel.initial_shear", Type::boolean, true, "",
           "Start every fluid particle (and the cell) on the steady linear profile v_x = 2 v y / H (false: at rest).",
           {}, {}});
    s.add({"surface.file", Type::string, std::string(""), "", "Closed wall surface (STL or gmsh .msh), in um.", {}, {}});
    s.add({"surface.periodic_x", Type::boolean, false, "",
           "Periodic along x: the triangles on the planes of least and largest x are end caps.", {}, {}});
    s.add({"surface.section_x", Type::real, -1.0, "um", "x of the flow-rate section (negative: the middle).", {}, {}});
    real("fluid.plasma_density", 1025.0, "kg/m^3", "Plasma rest density.");
    real("fluid.plasma_viscosity", 1e-3, "Pa s", "Plasma dynamic viscosity.");
    real("fluid.cytoplasm_density", 1050.0, "kg/m^3", "Cytoplasm rest density.");
    real("fluid.cytoplasm_viscosity", 5e-3, "Pa s", "Cytoplasm dynamic viscosity.");
    real("fluid.membrane_density", 1098.0, "kg/m^3", "Membrane particle rest density.");
    real("fluid.membrane_viscosity", 1e-3, "Pa s", "Membrane particle viscosity.");
    real("sph.dp", 0.4, "um", "Particle spacing (quick preset 0.5, paper 0.4).");
    real("sph.h_factor", 1.3, "", "Smoothing length h over dp.");
    s.add({"sph.kernel", Type::string, std::string("wendland_c2"), "", "Smoothing kernel.", {}, {"wendland_c2", "cubic_spline"}});
    real("sph.sound_speed", 0.0, "m/s",
         "Sound speed (0: auto, max(10 u_max, sqrt(dp_drive / (0.01 rho)), sqrt(tau / (0.01 rho))), raised to where "
         "the CFL step equals the viscous step: a stiffer fluid at no cost in steps).", non_negative());
    s.add({"sph.background_pressure", Type::real, 0.0, "Pa", "Added to every pressure (equation of state).", {}, {}});
    real("sph.density_diffusion", 0.1, "",
         "delta of the density diffusion term (0: off); it acts only between particles of one material of one "
         "cell (plasma with plasma, a cell's cytoplasm with its own cytoplasm, a membrane with itself).",
         non_negative());
    s.add({"sph.density_diffusion_form", Type::string, std::string("molteni"), "",
           "delta-sph: the density diffusion acts on the density difference less the part that a linear density "
           "field explains (Antuono et al. 2010, with the renormalised gradient over the same partners), so a "
           "pressure gradient gives no diffusion where the partners are cut off at a membrane or the plasma's "
           "edge; molteni: the uncorrected term (Molteni & Colagrossi 2009), the earlier rule (docs: model/sph.md, "
           "Density diffusion).",
           {}, {"delta-sph", "molteni"}});
    s.add({"sph.diffusion_across_membranes", Type::boolean, false, "",
           "The earlier rule, kept for comparison: density diffusion between every pair of fluid particles, "
           "across membranes too (cells then lose volume; README, Cells).", {}, {}});
    real("sph.cfl", 0.25, "", "dt <= cfl h / (c + v_max).");
    real("sph.viscous_number", 0.17, "",
         "dt <= viscous_number h^2 / nu_max. 0.17 is below the Gershgorin bound of the discrete viscous operator "
         "(0.1766 on a cubic lattice, 0.177-0.182 in the S2 and S1 quick runs; each run records it in flow.h5 and warns if "
         "the step's own viscous number is above it); Morris's 0.125 is the earlier default (README, Time step).");
    s.add({"sph.viscosity_substeps", Type::boolean, false, "",
           "Integrate the viscosity above the plasma's (the cytoplasm's excess) in sub-steps of each step, so that "
           "the step's viscous limit is the plasma's: the automatic sound speed then falls to MODEL.md's rule "
           "(no longer raised to the cytoplasm's viscous step) and the step to its CFL limit. Pays where the rule's "
           "sound speed is enough: S2 at dp 0.4 (density errors below 1 %); not for a blocking stenosis, nor for S1 "
           "unless sph.sound_speed is set (6 m/s: DI within 0.21 %; README, Time step: the cytoplasm's viscosity in "
           "sub-steps).", {}, {}});
    real("sph.force_number", 0.25, "", "dt <= force_number sqrt(h / a_max).");
    real("sph.skin", 0.15, "", "Neighbour-list skin over h.");
    s.add({"sph.precision", Type::string, std::string("mixed"), "",
           "Pair loop arithmetic: mixed (pair terms and each particle's sums over its partners in float, "
           "positions relative to the box; the totals, every state variable and the integration in double), "
           "or double throughout (1.15-1.6x slower in bench_flow).", {}, {"mixed", "double"}});
    s.add({"sph.min_particles_across", Type::integer, std::int64_t{5}, "",
           "Refuse a dp that puts fewer particles across the narrowest diameter.", at_least(2), {}});
    real("sph.wall_penalty", 0.2, "",
         "Wall penalty k in c^2 / dp: a fluid particle that has gone past the wall surface by -s is pushed back "
         "with k c^2 / dp (s / delta)^2 along the surface normal (delta = sph.wall_penalty_depth; README, Wall "
         "penalty). Nothing on the fluid side. 0: off (the Adami wall alone).", non_negative());
    real("sph.wall_penalty_depth", 0.25, "", "Depth delta beyond the wall surface, in dp, at which the wall penalty is k c^2 / dp.");
    real("sph.max_density_error", 0.05, "", "Stop as unstable when |rho/rho0 - 1| exceeds this anywhere.");
    s.add({"drive.inlet_pressure", Type::real, 1000.0, "Pa", "Inlet pressure (realised as a body force, periodic).", {}, {}});
    s.add({"drive.outlet_pressure", Type::real, 0.0, "Pa", "Outlet pressure.", {}, {}});
    s.add({"cells.layout", Type::string, std::string("none"), "",
           "Red blood cells: none; one cell (single, at cells.center_x); a train of cells.count cells, the "
           "last one's centre at cells.l1 from the inlet, centres cells.spacing apart; or a list (cells.centers).", {},
           {"none", "single", "train", "list"}});
    s.add({"cells.centers", Type::string, std::string(""), "um",
           "List layout: centres as \"x y z; x y z; ...\" (1st = nearest the constriction).", {}, {}});
    s.add({"cells.axes", Type::string, std::string(""), "",
           "List layout: symmetry-axis directions \"ax ay az; ...\", one per centre (empty: cells.axis for all).", {}, {}});
    s.add({"cells.kb_scales", Type::string, std::string(""), "",
           "Per-cell factors on K_B \"f1 f2 ...\" (empty: cells.kb_scale for every cell).", {}, {}});
    s.add({"cells.membrane_file", Type::string, std::string(""), "", "Membrane file from shapegen (HDF5).", {}, {}});
    s.add({"cells.count", Type::integer, std::int64_t{1}, "", "Number of cells of a train.", at_least(1), {}});
    real("cells.l1", 3.4, "um", "Train: distance from the last (upstream) cell's centre to the inlet x = 0.", non_negative());
    real("cells.spacing", 4.0, "um", "Train: distance between consecutive centres.");
    s.add({"cells.center_x", Type::real, -1.0, "um", "Single cell: x of the centre (negative: middle of the domain).", {}, {}});
    s.add({"cells.axis", Type::string, std::string("x"), "", "Direction of the cells' symmetry axis.", {}, {"x", "y", "z"}});
    s.add({"cells.kb_scale", Type::real, 1.0, "", "Factor on the membrane file's bending constant K_B (S4).", {}, {}});
    s.add({"cells.area_scale", Type::real, 1.0, "",
           "Factor on the membrane file's area moduli K_a and K_A, every cell (1: the published moduli; README, Cells: area).",
           {}, {}});
    real("cells.clearance", 0.0, "",
         "Plasma and cytoplasm are kept this many dp away from a membrane (0: chosen per cell so that its "
         "cytoplasm count x dp^3 equals V_rest minus the membrane's inner half-shell).", non_negative());
    real("cells.contact_strength", 0.2, "",
         "Contact force between a membrane and any particle of another material or cell, and between membrane nodes "
         "and the wall: a = strength c^2 / dp (m_j / (rho_plasma dp^3)) (1 - r / r_c)^2, r the distance to the "
         "membrane's surface (cells.contact_model) or to the node (0: off).", non_negative());
    s.add({"cells.contact_model", Type::string, std::string("surface"), "",
           "What a fluid particle is repelled from: surface (the nearest point of the membrane's triangles, "
           "MembraneContact) or nodes (the membrane nodes only, the earlier rule: at r_c 0.5 dp it leaves a patch of "
           "every triangle uncovered; README, Cells). The wall contact is node-based in both.", {},
           {"surface", "nodes"}});
    real("cells.volume_coupling", 1.0, "",
         "Stiffness K of the coupling of each membrane's enclosed volume V to the SPH volume V_c of its contents "
         "(cytoplasm + half the membrane particles), E = K/2 ((V - V_c)/V_c)^2 V_c, in units of the cytoplasm's "
         "bulk modulus rho c^2 (0: off).", non_negative());
    real("cells.contact_range", 0.5, "",
         "r_c of the contact force with fluid particles and other membranes, in dp (from the membrane surface, or "
         "from its nodes with cells.contact_model = nodes).");
    real("cells.contact_range_wall", 1.0, "", "r_c of the contact force with wall particles, in dp.");
    real("cells.reference_start", 0.03, "ms",
         "Blocked test: the leading cell's unobstructed speed and the flow rate are averaged from this time (after "
         "the flow has developed from rest: the viscous time a^2/nu of a 10 um tube is 0.025 ms) until its front "
         "(largest node x) reaches the start of the constriction.", non_negative());
    real("cells.blocked_window", 1.0, "",
         "Blocked test: window length in cell diameters at the reference speed (diameter / speed).");
    real("cells.blocked_advance", 0.1, "",
         "Blocked test: neither the front nor the centre advanced this many cell diameters over the window ...");
    real("cells.blocked_flow", 0.5, "", "... and the window-mean flow rate is below this fraction of the reference.");
    s.add({"run.stop_when", Type::string, std::string("end_time"), "",
           "Stop at run.end_time, or earlier: when the 1st cell's centre reaches the narrowest section, or the "
           "outlet (x = L along its path), or the outlet or the blocked test holds, or every cell has reached "
           "the outlet (or the 1st is blocked), or (the shear channel) the 1st cell's tank-treading measures are "
           "steady (run.steady_tolerance; run.end_time or run.end_strain is then the cap). A run that reaches "
           "run.end_time first reports the 1st cell as \"not passed by T_max\".", {},
           {"end_time", "first_cell_at_narrowest", "first_cell_at_outlet", "first_cell_blocked_or_at_outlet",
            "cells_done", "tank_treading_steady"}});
    real("run.steady_tolerance", 0.01, "",
         "With run.stop_when = tank_treading_steady: the largest relative change of the mean tank-treading rate, "
         "L/W seen along y and inclination (changes below 0.1 degree pass) between the last two periods and the two "
         "before the last one (one period earlier).", positive());
    real("run.stop_past_narrowest", 0.0, "um",
         "With run.stop_when = first_cell_at_narrowest: stop once the 1st cell's centre is this far past the "
         "narrowest section (0: at the crossing).", non_negative());
    real("run.end_time", 0.02, "ms", "Simulated time to reach.");
    real("run.end_strain", 0.0, "",
         "Sheared channel: stop at this strain (shear rate x time) instead of run.end_time (0: off).", non_negative());
    real("run.output_interval", 0.002, "ms", "Time between VTK outputs.");
    real("run.series_interval", 0.0, "ms", "Time between time-series samples (0: output_interval / 10).", non_negative());
    real("run.checkpoint_interval", 0.01, "ms", "Time between checkpoints (0: only at the end and on SIGINT/SIGTERM).", non_negative());
    s.add({"run.output_dir", Type::string, std::string("results/flow"), "", "Output directory (created).", {}, {}});
    s.add({"run.threads", Type::integer, std::int64_t{0}, "", "OpenMP threads (0: all cores, or OMP_NUM_THREADS; at most 1024).",
           in_range(0, kMaxThreads, true, true), {}});
    s.add({"run.vtk", Type::boolean, true, "", "Write particle VTK files.", {}, {}});
    real("run.progress_interval", 5.0, "s", "Wall-clock seconds between progress lines.");
    s.add({"run.max_steps", Type::integer, std::int64_t{0}, "", "Stop after this many steps (0: no limit).", at_least(0), {}});
    real("run.max_memory", 0.0, "GB",
         "Refuse a scene whose estimated memory exceeds this (0: 80 % of the machine's memory).", non_negative());
    return s;
  }();
  return s;
}

// A particle counts as escaped once it is more than dp / 2 beyond the wall surface, i.e. among
// the wall particles (lattice particles start up to dp / 2 from the surface on either side).
namespace {

// "a b c; d e f" -> triples; throws naming the key.
std::vector<Eigen::Vector3d> parse_triples(const std::string& text, const std::string& key) {
  std::vector<Eigen::Vector3d> out;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ';')) {
    if (item.find_first_not_of(" \t") == std::string::npos) continue;
    std::istringstream one(item);
    Eigen::Vector3d v;
    std::string rest;
    if (!(one >> v(0) >> v(1) >> v(2)) || (one >> rest))
      throw config::ConfigError("key '" + key + "': expected \"x y z; x y z; ...\", got \"" + text + "\"");
    out.push_back(v);
  }
  return out;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& key) {
  std::vector<double> out;
  std::istringstream s(text);
  std::string tok;
  while (s >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0')
      throw config::ConfigError("key '" + key + "': expected numbers separated by spaces, got \"" + text + "\"");
    out.push_back(v);
  }
  return out;
}

}  // namespace

void check_lengths(const config::Config& cfg) {
  for (const auto& k : schema().keys()) {
    if (k.unit != "um" || k.type != config::Type::real) continue;
    const double v = cfg.real(k.key);
    if (!(std::abs(v) <= kMaxLength)) {
      std::ostringstream s;
      s << "key '" << k.key << "': expected a length within +-" << kMaxLength << " um (1 m), got " << v;
      throw config::ConfigError(s.str());
    }
  }
}

void resolve_paths(config::Config& cfg) {
  namespace fs = std::filesystem;
  for (const char* key : {"cells.membrane_file", "surface.file"}) {
    const std::string v = cfg.string(key);
    if (v.empty()) continue;
    std::error_code ec;
    const fs::path c = fs::canonical(v, ec);  // a file that does not exist stays as given: its reader names it
    if (!ec) cfg.resolve(key, c.string(), "the absolute path of " + v);
  }
  const std::string out = cfg.string("run.output_dir");
  if (!out.empty()) {
    std::error_code ec;
    const fs::path a = fs::weakly_canonical(fs::absolute(out), ec);
    cfg.resolve("run.output_dir", (ec ? fs::absolute(out) : a).string(), "the absolute path of " + out);
  }
}

double sample_interval(const config::Config& cfg) {
  return cfg.real("run.series_interval") > 0 ? cfg.real("run.series_interval") * units::ms
                                             : 0.1 * cfg.real("run.output_interval") * units::ms;
}

double Scene::shear_rate() const { return channel ? 2.0 * channel->plate_velocity / channel->height : 0.0; }

bool Scene::escaped(double x, double y, double z) const {
  if (channel) return std::abs(y) > 0.5 * channel->height + 0.5 * sph.dp;
  return !query->inside(x, y, z) && query->distance(x, y, z) > 0.5 * sph.dp;
}

// ---- build_scene: one function per section of the scene file ----
// Each takes what the sections before it made (the Scene so far, the seeded lattice) and reads
// its own keys; build_scene calls them in the order below, which is also the order of the log
// lines and of the refusals: the cells' file (for the run's size), the geometry (with the
// seeding), the SPH parameters, the fluids, the drive, the sound speed (the time step's), the
// run's length and outputs, the cells, the channel's initial shear.
namespace {

// What the sections share: the configuration, the seeding's spacing and wall layers, the run's
// memory limit and the cells' membrane file (read first: the run's size counts its nodes).
struct SceneBuild {
  const config::Config& cfg;
  bool seed;
  std::ostream& log;
  double dp = 0, h = 0;
  int layers = 0;
  double rho_pl = 0;  // plasma rest density (internal units): the fluid and the walls are seeded at it
  double limit = 0;   // run.max_memory in bytes
  std::optional<MembraneFileData> membrane;  // cells.layout != none
  double cells = 0;                          // their count (for the run's size)
  double end_time = 0;                       // run.end_time for the run's size (0 with run.end_strain)

  SceneBuild(const config::Config& c, bool s, std::ostream& l) : cfg(c), seed(s), log(l) {
    using namespace units;
    dp = cfg.real("sph.dp");
    h = cfg.real("sph.h_factor") * dp;
    layers = static_cast<int>(std::ceil(2.0 * h / dp - 1e-9));
    rho_pl = cfg.real("fluid.plasma_density") * kg_per_m3;
    limit = memory_limit_bytes(cfg.real("run.max_memory"));
    end_time = cfg.real("run.end_strain") > 0 ? 0.0 : cfg.real("run.end_time") * ms;  // strain: run_section
  }
  double wall() const { return 2.0 * layers * dp; }  // the wall layers on both sides

  // sph.min_particles_across: refuses a dp that puts fewer particles across `dmin` (um).
  void refuse_dp(double dmin, const std::string& where) const {
    const auto min_across = cfg.integer("sph.min_particles_across");
    if (dmin / dp < static_cast<double>(min_across)) {
      std::ostringstream s;
      s << "key 'sph.dp': " << dp << " um puts " << dmin / dp << " particles across the " << where << " ("
        << dmin << " um); at least " << min_across
        << " are required (sph.min_particles_across) so that the velocity profile there is resolved by "
           "at least two particles per radius";
      throw config::ConfigError(s.str());
    }
  }
  // The run's size from the geometry's bounding box (lx, ly, lz) and wall mesh, before gmsh or
  // the seeding, against run.max_memory; then with the cells' nodes and time-series rows.
  void check_size(double lx, double ly, double lz, double mesh_area, double mesh_size, const std::string& keys) const {
    RunSize rs =
        estimate_run_size(lx, ly, lz, dp, cfg.real("sph.h_factor"), cfg.real("sph.skin"), mesh_area, mesh_size);
    check_run_size(rs, limit, keys + ", sph.dp, sph.h_factor");
    if (membrane) {
      add_cells(rs, cells, membrane->topo.num_nodes);
      add_samples(rs, end_time / sample_interval(cfg), cells);
      check_run_size(rs, limit, "cells.count or cells.centers (the cells' " + std::to_string(membrane->topo.num_nodes) +
                                    " nodes each)", "fewer cells");
    }
    log << describe(rs, limit) << "\n";
  }
};

// The geometry section's result besides the Scene's fields: the seeded lattice (only its box
// on a resume) and the widest radius (the sound speed's velocity estimate).
struct Geometry {
  Seeded seeded;
  double max_radius = 0;
};

// [cells] layout and membrane_file, read before anything is sized: the file is small and its
// sizes are checked on reading; the run's size counts the cells' nodes before a placement or a
// particle is made (a train of 1e7 cells allocated 24 GB).
void cells_file_section(SceneBuild& b) {
  const auto& cfg = b.cfg;
  const std::string layout = cfg.string("cells.layout");
  if (layout == "none") return;
  const std::string mf = cfg.string("cells.membrane_file");
  if (mf.empty()) throw config::ConfigError("key 'cells.membrane_file': required when cells.layout = \"" + layout + "\"");
  const std::string& centers = cfg.string("cells.centers");
  b.cells = layout == "single"  ? 1.0
            : layout == "train" ? static_cast<double>(cfg.integer("cells.count"))
                                : static_cast<double>(std::count(centers.begin(), centers.end(), ';') + 1);
  b.membrane = read_membrane_file(mf);
}

// [capillary]: the stenosed tube (gmsh surface, CGAL queries), periodic along x.
Geometry capillary_section(const SceneBuild& b, Scene& sc) {
  const auto& cfg = b.cfg;
  auto& log = b.log;
  Geometry g;
  CapillaryParams cp{cfg.real("capillary.length"), cfg.real("capillary.inlet_diameter"),
                     cfg.real("capillary.outlet_diameter"), cfg.real("capillary.constriction_diameter"),
                     cfg.real("capillary.corner_radius"), cfg.real("capillary.narrow_length"),
                     cfg.real("capillary.constriction_x")};
  sc.profile.emplace(cp);  // throws std::invalid_argument for impossible geometry
  b.refuse_dp(cp.d_c, "narrowest section");
  const double ms = cfg.real("capillary.mesh_size") > 0 ? cfg.real("capillary.mesh_size") : b.dp;
  const double dmax = std::max(cp.d_in, cp.d_out);
  b.check_size(cp.length, dmax + b.wall(), dmax + b.wall(), std::numbers::pi * dmax * cp.length, ms,
               "capillary.length, capillary.inlet_diameter, capillary.outlet_diameter, capillary.mesh_size");
  sc.surface = build_capillary_surface(*sc.profile, ms);
  log << "capillary: L " << cp.length << " um, d_i " << cp.d_in << ", d_o " << cp.d_out << ", d_c " << cp.d_c
      << ", R " << cp.corner_radius << ", l " << cp.narrow_length << ", narrowest at x = " << cp.constriction_x
      << " um; transitions " << sc.profile->transition_in_length() << " / " << sc.profile->transition_out_length()
      << " um; gmsh surface " << sc.surface.x.cols() << " nodes, " << sc.surface.triangles.size() << " triangles\n";
  sc.query = std::make_unique<SurfaceQuery>(sc.surface);
  sc.flow_length = cp.length;
  sc.section_x = cp.constriction_x;
  g.max_radius = sc.profile->max_radius();
  if (b.seed) g.seeded = seed_surface(sc.surface, *sc.query, b.dp, b.layers, true, b.rho_pl, b.rho_pl);
  else g.seeded.box = surface_lattice(sc.surface, b.dp, b.layers, true).box;  // a resume: the run's box, not seeded
  return g;
}

// [channel]: the shear channel between two plates, periodic along x and z; the plate speed
// from channel.plate_velocity or channel.shear_stress (channel.initial_shear: shear_start).
Geometry channel_section(const SceneBuild& b, Scene& sc) {
  using namespace units;
  const auto& cfg = b.cfg;
  auto& log = b.log;
  Geometry g;
  double v = cfg.real("channel.plate_velocity");
  const double tau = cfg.real("channel.shear_stress");
  if (tau != 0) {
    if (v != 0)
      throw config::ConfigError("keys 'channel.shear_stress' and 'channel.plate_velocity': set one of them, not both");
    // tau = 2 v mu / H  ->  v = tau H / (2 mu); internal units: m/s = um/us
    v = tau * Pa * cfg.real("channel.height") / (2.0 * cfg.real("fluid.plasma_viscosity") * Pa_s);
    log << "channel: shear stress " << tau << " Pa -> plate speed " << v << " m/s, shear rate "
        << 2.0 * v / cfg.real("channel.height") * 1e6 << " 1/s\n";
  }
  sc.channel = ChannelParams{cfg.real("channel.length"), cfg.real("channel.height"), cfg.real("channel.width"), v};
  b.refuse_dp(sc.channel->height, "channel height");
  b.check_size(sc.channel->length, sc.channel->height + b.wall(), sc.channel->width, 0, 0,
               "channel.length, channel.height, channel.width");
  sc.section_x = 0.5 * sc.channel->length;
  g.max_radius = 0.5 * sc.channel->height;
  g.seeded = seed_channel(*sc.channel, b.dp, b.layers, b.rho_pl, b.rho_pl);  // cheap: seeded on a resume too, for the box
  sc.flow_length = g.seeded.box.length(0);
  if (!b.seed) g.seeded.particles = sph::ParticleSet{};
  return g;
}

// [surface]: a closed wall surface from a file (STL or gmsh .msh), periodic along x or not.
Geometry surface_section(const SceneBuild& b, Scene& sc) {
  const auto& cfg = b.cfg;
  auto& log = b.log;
  Geometry g;
  const std::string file = cfg.string("surface.file");
  if (file.empty()) throw config::ConfigError("key 'surface.file': required when geometry.type = \"surface\"");
  const bool periodic = cfg.boolean("surface.periodic_x");
  sc.surface = load_surface(file, periodic);
  sc.query = std::make_unique<SurfaceQuery>(sc.surface);
  const Eigen::Vector3d lo = sc.surface.x.rowwise().minCoeff(), hi = sc.surface.x.rowwise().maxCoeff();
  b.check_size(hi(0) - lo(0) + b.wall(), hi(1) - lo(1) + b.wall(), hi(2) - lo(2) + b.wall(), 0, 0,
               "surface.file's extent");
  sc.flow_length = hi(0) - lo(0);
  sc.section_x = cfg.real("surface.section_x") >= 0 ? cfg.real("surface.section_x") : 0.5 * (lo(0) + hi(0));
  g.max_radius = 0.5 * std::max(hi(1) - lo(1), hi(2) - lo(2));
  log << "surface: " << file << ", " << sc.surface.x.cols() << " nodes, " << sc.surface.triangles.size()
      << " triangles, periodic_x " << (periodic ? "yes" : "no") << "\n";
  if (b.seed) g.seeded = seed_surface(sc.surface, *sc.query, b.dp, b.layers, periodic, b.rho_pl, b.rho_pl);
  else g.seeded.box = surface_lattice(sc.surface, b.dp, b.layers, periodic).box;  // a resume: the run's box, not seeded
  return g;
}

// [geometry] type: one of the three above.
Geometry geometry_section(const SceneBuild& b, Scene& sc) {
  if (sc.type == "capillary") return capillary_section(b, sc);
  if (sc.type == "channel") return channel_section(b, sc);
  return surface_section(b, sc);
}

// [sph] but the sound speed and the wall penalty (sound_speed_section): the spacing the seeding
// used (or a resumed run's, `seeded_dp`), the kernel, the step's numbers, the pair loop's
// precision, the density diffusion and the viscosity sub-steps.
void sph_section(const SceneBuild& b, Scene& sc, const Seeded& seeded, double seeded_dp) {
  using namespace units;
  const auto& cfg = b.cfg;
  SphParams& p = sc.sph;
  p.dp = seeded.dp > 0 ? seeded.dp : (seeded_dp > 0 ? seeded_dp : b.dp);
  p.h = cfg.real("sph.h_factor") * p.dp;
  p.kernel = sph::parse_kernel(cfg.string("sph.kernel"));
  p.p_background = cfg.real("sph.background_pressure") * Pa;
  p.delta = cfg.real("sph.density_diffusion");
  p.cfl = cfg.real("sph.cfl");
  p.visc = cfg.real("sph.viscous_number");
  p.force = cfg.real("sph.force_number");
  p.skin = cfg.real("sph.skin");
  p.mixed_precision = cfg.string("sph.precision") == "mixed";
  p.diffusion_across = cfg.boolean("sph.diffusion_across_membranes");
  p.diffusion_correction = cfg.string("sph.density_diffusion_form") == "delta-sph";
  if (cfg.boolean("sph.viscosity_substeps")) p.mu_explicit = cfg.real("fluid.plasma_viscosity") * Pa_s;
  sc.max_density_error = cfg.real("sph.max_density_error");
}

// [fluid]: each species' rest density and viscosity (the walls take the plasma's).
void fluid_section(const SceneBuild& b, Scene& sc) {
  using namespace units;
  using sph::Species;
  const auto& cfg = b.cfg;
  auto& S = sc.sph.species;
  S[int(Species::plasma)] = {b.rho_pl, cfg.real("fluid.plasma_viscosity") * Pa_s, {0, 0, 0}};
  S[int(Species::cytoplasm)] = {cfg.real("fluid.cytoplasm_density") * kg_per_m3, cfg.real("fluid.cytoplasm_viscosity") * Pa_s, {0, 0, 0}};
  S[int(Species::membrane)] = {cfg.real("fluid.membrane_density") * kg_per_m3, cfg.real("fluid.membrane_viscosity") * Pa_s, {0, 0, 0}};
  S[int(Species::wall)] = {b.rho_pl, S[int(Species::plasma)].mu, {0, 0, 0}};
}

// [drive]: the pressure drop, realised as the equivalent body force g_k = dp / (rho_k L) along
// x on every fluid species. Returns the drop (internal units).
double drive_section(const SceneBuild& b, Scene& sc) {
  using namespace units;
  const auto& cfg = b.cfg;
  auto& S = sc.sph.species;
  const double dP = (cfg.real("drive.inlet_pressure") - cfg.real("drive.outlet_pressure")) * Pa;
  for (int k = 0; k < 3; ++k) S[k].g = {dP / (S[k].rho0 * sc.flow_length), 0, 0};
  return dP;
}

// sph.sound_speed (the time step's CFL limit follows it), and what scales with c^2: the wall
// penalty (sph.wall_penalty, sph.wall_penalty_depth).
// Sound speed rule (MODEL.md): c >= max(10 u_max, sqrt(dp / (0.01 rho))), plus the same bound
// for the plates' shear stress; u_max estimated as the centre speed of Poiseuille flow in the
// widest section, or the plate speed. Where the viscous limit sets a shorter step than the CFL
// limit would at that c (runs with cytoplasm), c is raised until the two steps are equal: the
// fluid gets stiffer (smaller density errors, less volume drift of the cells) for free.
void sound_speed_section(const SceneBuild& b, Scene& sc, double dP, double max_radius) {
  using sph::Species;
  const auto& cfg = b.cfg;
  SphParams& p = sc.sph;
  const auto& S = p.species;
  double c = cfg.real("sph.sound_speed");
  if (c == 0) {
    const double G = std::abs(dP) / sc.flow_length;
    double u = G * max_radius * max_radius / (4.0 * S[0].mu);
    double stress = std::abs(dP);
    if (sc.channel) {
      u = std::max(G * sc.channel->height * sc.channel->height / (8.0 * S[0].mu), std::abs(sc.channel->plate_velocity));
      stress = std::max(stress, std::abs(sc.shear_rate()) * S[0].mu);
    }
    const double c_rule = std::max(10.0 * u, std::sqrt(stress / (0.01 * S[0].rho0)));
    double nu = S[0].mu / S[0].rho0;
    if (cfg.string("cells.layout") != "none")
      for (int k : {int(Species::cytoplasm), int(Species::membrane)})
        nu = std::max(nu, explicit_viscosity(S[k].mu, p.mu_explicit) / S[k].rho0);  // the step's viscous limit's
    const double c_free = p.cfl * p.h / (p.visc * p.h * p.h / nu) - 2.0 * u;  // room for v_max up to 2 u
    c = std::max(c_rule, c_free);
    if (c <= 0) c = 1.0;
    b.log << "sound speed (auto): " << c << " m/s (rule " << c_rule << " m/s with u_max estimate " << u
          << " m/s; no-cost bound " << c_free << " m/s)\n";
  }
  p.c = c;
  sc.wall_penalty = cfg.real("sph.wall_penalty") * p.c * p.c / p.dp;
  sc.wall_penalty_depth = cfg.real("sph.wall_penalty_depth") * p.dp;
}

// [run]: the simulated time (run.end_time, or run.end_strain over the shear rate) and the
// outputs' counts it gives: time-series rows (held in memory) and VTK frames (files).
void run_section(const SceneBuild& b, Scene& sc) {
  using namespace units;
  const auto& cfg = b.cfg;
  sc.end_time = cfg.real("run.end_time") * ms;
  if (cfg.real("run.end_strain") > 0) {
    if (sc.shear_rate() == 0)
      throw config::ConfigError("key 'run.end_strain': needs geometry.type = \"channel\" with moving plates "
                                "(channel.shear_stress or channel.plate_velocity)");
    sc.end_time = cfg.real("run.end_strain") / std::abs(sc.shear_rate());
    b.log << "run: strain " << cfg.real("run.end_strain") << " -> end time " << sc.end_time / ms << " ms\n";
  }
  if (cfg.string("run.stop_when") == "tank_treading_steady" && (!sc.channel || !b.membrane))
    throw config::ConfigError("key 'run.stop_when' = \"tank_treading_steady\": needs geometry.type = \"channel\" "
                              "with cells (the tank-treading measures are the shear channel's)");
  const double samples = sc.end_time / sample_interval(cfg), frames = sc.end_time / (cfg.real("run.output_interval") * ms);
  if (!(samples <= kMaxSamples) || !(frames <= kMaxFrames)) {
    std::ostringstream s;
    s << "keys 'run.end_time' (or run.end_strain), 'run.output_interval', 'run.series_interval': " << samples
      << " time-series samples and " << frames << " output frames; at most " << kMaxSamples << " and " << kMaxFrames;
    throw config::ConfigError(s.str());
  }
}

// [cells] layout, centres, axes, K_B factors: where each cell goes, in the order of the cells
// (the 1st nearest the constriction). The y and z of the centres: the channel's mid-plane, or
// the middle of the box.
std::vector<CellPlacement> cell_placements(const SceneBuild& b, const Scene& sc, const sph::Box& box) {
  const auto& cfg = b.cfg;
  const std::string layout = cfg.string("cells.layout");
  if (layout == "train") {
    const std::int64_t n = cfg.integer("cells.count");
    const double last = cfg.real("cells.l1") + static_cast<double>(n - 1) * cfg.real("cells.spacing");
    if (!(last < sc.flow_length)) {
      std::ostringstream s;
      s << "keys 'cells.count', 'cells.spacing', 'cells.l1': a train of " << n << " cells "
        << cfg.real("cells.spacing") << " um apart from x = " << cfg.real("cells.l1") << " um ends at x = " << last
        << " um, beyond the flow length " << sc.flow_length << " um (periodic: the cells would overlap)";
      throw config::ConfigError(s.str());
    }
  }
  const std::string ax = cfg.string("cells.axis");
  const Eigen::Vector3d axis = ax == "x" ? Eigen::Vector3d::UnitX() : ax == "y" ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  std::vector<CellPlacement> pl;
  const double cy = sc.channel ? 0.0 : 0.5 * (box.lo[1] + box.hi[1]);
  const double cz = sc.channel ? 0.5 * box.length(2) : 0.5 * (box.lo[2] + box.hi[2]);
  const double kb = cfg.real("cells.kb_scale");
  if (layout == "single") {
    const double x = cfg.real("cells.center_x") >= 0 ? cfg.real("cells.center_x") : 0.5 * sc.flow_length;
    pl.push_back({{x, cy, cz}, axis, kb});
  } else if (layout == "train") {
    // numbered from the one nearest the constriction (1st) back to the inlet
    const int n = static_cast<int>(cfg.integer("cells.count"));
    for (int k = n - 1; k >= 0; --k) pl.push_back({{cfg.real("cells.l1") + k * cfg.real("cells.spacing"), cy, cz}, axis, kb});
  } else {
    const auto centers = parse_triples(cfg.string("cells.centers"), "cells.centers");
    if (centers.empty()) throw config::ConfigError("key 'cells.centers': required when cells.layout = \"list\"");
    const auto axes = parse_triples(cfg.string("cells.axes"), "cells.axes");
    if (!axes.empty() && axes.size() != centers.size())
      throw config::ConfigError("key 'cells.axes': " + std::to_string(axes.size()) + " axes for " +
                                std::to_string(centers.size()) + " centres");
    for (size_t k = 0; k < centers.size(); ++k) pl.push_back({centers[k], axes.empty() ? axis : axes[k], kb});
  }
  const auto scales = parse_numbers(cfg.string("cells.kb_scales"), "cells.kb_scales");
  if (!scales.empty()) {
    if (scales.size() != pl.size())
      throw config::ConfigError("key 'cells.kb_scales': " + std::to_string(scales.size()) + " factors for " +
                                std::to_string(pl.size()) + " cells");
    for (size_t k = 0; k < pl.size(); ++k) pl[k].kb_scale = scales[k];
  }
  for (auto& c : pl) c.area_scale = cfg.real("cells.area_scale");
  return pl;
}

// [cells]: the red blood cells from the membrane file (cells_file_section): their placements,
// the contact force's keys (SphParams), the volume coupling (in units of the cytoplasm's
// rho c^2), and, on a fresh run, their membrane and cytoplasm particles (cells.clearance).
void cells_section(SceneBuild& b, Scene& sc, const sph::Box& box, sph::ParticleSet& particles) {
  using sph::Species;
  const auto& cfg = b.cfg;
  auto& log = b.log;
  if (cfg.string("cells.layout") == "none") return;
  SphParams& p = sc.sph;
  p.contact = cfg.real("cells.contact_strength");
  p.contact_range = cfg.real("cells.contact_range");
  p.contact_range_wall = cfg.real("cells.contact_range_wall");
  p.contact_surface = cfg.string("cells.contact_model") == "surface";
  const auto& S = p.species;
  MembraneFileData file = std::move(*b.membrane);
  std::vector<CellPlacement> pl = cell_placements(b, sc, box);
  sc.membrane_digest = membrane_digest(file);
  sc.cells = std::make_unique<Cells>(std::move(file), std::move(pl));
  sc.cells->set_volume_coupling(cfg.real("cells.volume_coupling") * S[int(Species::cytoplasm)].rho0 * p.c * p.c);
  if (!b.seed) return;
  const size_t before = particles.size();
  sc.cells->seed(particles, sc.query.get(), sc.channel ? 0.5 * sc.channel->height : 0.0,
                 {p.dp, cfg.real("cells.clearance") * p.dp, S[int(Species::membrane)].rho0, S[int(Species::cytoplasm)].rho0});
  log << "cells: " << sc.cells->count() << " x " << sc.cells->nodes_per_cell() << " membrane nodes; particles "
      << before << " -> " << particles.size() << "\n";
  for (size_t c = 0; c < sc.cells->count(); ++c) {
    const auto& st = sc.cells->seed_stats()[c];
    log << "cell " << c + 1 << ": " << st.cytoplasm << " cytoplasm particles for " << st.fill_volume
        << " um^3 (count x dp^3 / volume " << st.cytoplasm * p.dp * p.dp * p.dp / st.fill_volume
        << ", mass / (rho dp^3) " << st.mass_ratio << ", clearance " << st.clearance << " um)\n";
  }
}

// channel.initial_shear: every fluid particle (the cells' too) on the steady linear profile
// v_x = 2 v y / H; after the cells are seeded.
void shear_start(const SceneBuild& b, const Scene& sc, sph::ParticleSet& particles) {
  if (!b.seed || sc.shear_rate() == 0 || !b.cfg.boolean("channel.initial_shear")) return;
  const double g = sc.shear_rate();
  for (size_t i = 0; i < particles.size(); ++i)
    if (!particles.is_wall(i)) particles.vx[i] = g * particles.y[i];
  b.log << "channel: particles start on the linear shear profile\n";
}

}  // namespace

Scene build_scene(const config::Config& cfg, bool seed, sph::ParticleSet& particles, std::ostream& log,
                  double seeded_dp) {
  Scene sc{cfg, cfg.string("geometry.type"), {}, {}, {}, nullptr, {}, {}, 0, 0, 0.05, 0, nullptr};
  check_lengths(cfg);
  SceneBuild b(cfg, seed, log);
  cells_file_section(b);
  Geometry geo = geometry_section(b, sc);
  sph_section(b, sc, geo.seeded, seeded_dp);
  fluid_section(b, sc);
  const double dP = drive_section(b, sc);
  sound_speed_section(b, sc, dP, geo.max_radius);
  run_section(b, sc);
  if (seed) particles = std::move(geo.seeded.particles);
  cells_section(b, sc, geo.seeded.box, particles);
  shear_start(b, sc, particles);
  if (seed) {
    log << "seeded (before cells): " << geo.seeded.fluid << " fluid and " << geo.seeded.wall << " wall particles, dp "
        << sc.sph.dp << " um, h " << sc.sph.h << " um, " << b.layers << " wall layers. " << geo.seeded.note << "\n";
  }
  sc.box = geo.seeded.box;  // on resume too (the checkpoint's box must be this one)
  return sc;
}

}  // namespace rbc::flow
