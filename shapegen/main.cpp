// shapegen: triangulated sphere -> minimised membrane energy -> biconcave rest shape.
// Writes the membrane file (HDF5) for flowsolver, a VTK surface, the energy history and the
// cross-section profile. See README.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>

#include "rbc/config.hpp"
#include "rbc/config_tool.hpp"
#include "rbc/io.hpp"
#include "rbc/measures.hpp"
#include "rbc/membrane_file.hpp"
#include "rbc/units.hpp"
#include "rbc/version.hpp"
#include "rbc/vtk_writer.hpp"
#include "rest_shape.hpp"
#include "membrane_set.hpp"
#include "schema.hpp"

namespace fs = std::filesystem;
using namespace rbc;

namespace {

std::string energy_csv(const std::vector<shapegen::HistoryRow>& h, const std::string& version) {
  std::ostringstream s;
  s.precision(10);
  s << "# shapegen energy history; " << version << "; energies in J, max_force in N\n";
  s << "evaluation,total";
  for (const auto& n : h.front().energy.names) s << ',' << n;
  s << ",V_over_V0,A_over_A0,max_force\n";
  for (const auto& r : h) {
    s << r.evaluation << ',' << r.energy.total / units::J;
    for (double v : r.energy.values) s << ',' << v / units::J;
    s << ',' << r.volume_ratio << ',' << r.area_ratio << ',' << r.max_force / units::N << '\n';
  }
  return s.str();
}

std::string profile_csv(const DiscShape& d, const std::string& label) {
  std::ostringstream s;
  s.precision(8);
  s << "# " << label << "\n";
  s << "# diameter_um=" << d.diameter << " max_thickness_um=" << d.max_thickness
    << " center_thickness_um=" << d.center_thickness << " dimple_top_um=" << d.dimple_top
    << " dimple_bottom_um=" << d.dimple_bottom << " mirror_mismatch_um=" << d.mirror_mismatch
    << " outer_radius_variation=" << d.outer_radius_variation
    << " biconcave=" << (d.is_biconcave() ? "yes" : "no") << "\n";
  s << "r_um,top_um,bottom_um,thickness_um\n";
  for (size_t i = 0; i < d.r.size(); ++i)
    s << d.r[i] << ',' << d.top[i] << ',' << -d.bottom[i] << ',' << d.top[i] + d.bottom[i] << '\n';
  return s.str();
}

// The provenance an output beside the membrane file names: the version and config of the run
// that made it.
struct Provenance {
  std::string version, config_toml;
};

// One of the outputs beside the membrane file (the .vtp, the CSV files), made by
// make(path, provenance). Where the membrane file was kept (its cells unchanged), so is the
// output when it holds the bytes this run makes under the kept file's provenance: the four files
// stay one result of the one version named in them all, and keep their time stamps. Otherwise
// (no membrane kept, the output missing or different) it is written with this run's provenance.
// Returns true when it was written.
bool write_beside(const fs::path& path, const Provenance* kept, const Provenance& now,
                  const std::function<void(const std::string&, const Provenance&)>& make) {
  std::error_code ec;
  if (kept && fs::is_regular_file(path, ec)) {
    const io::AtomicFile af(path);  // a temporary beside it, removed at the end of this block
    make(af.tmp_path(), *kept);
    auto bytes = [](const std::string& p) {
      std::ifstream f(p, std::ios::binary);
      std::ostringstream s;
      s << f.rdbuf();
      return f ? std::optional<std::string>(s.str()) : std::nullopt;
    };
    const auto a = bytes(af.tmp_path()), b = bytes(path.string());
    if (a && b && *a == *b) return false;
  }
  make(path.string(), now);
  return true;
}

int run(const config::Config& cfg) {
  using namespace units;
  const std::string dir = cfg.string("output.dir"), name = cfg.string("output.name");
  if (name.empty() || name.find('/') != std::string::npos)
    throw config::ConfigError("key 'output.name': expected a file base name without '/', got \"" + name + "\"");
  const io::OutputDir out_dir(dir);  // removed again if the run is refused before it writes
  const io::DirLock lock(dir);  // one writer per output directory
  if (const int n = io::remove_stale_temporaries(dir))
    std::printf("removed %d temporaries left by a killed run in %s\n", n, dir.c_str());
  const fs::path base = fs::path(dir) / name;

  const int nodes = static_cast<int>(cfg.integer("mesh.nodes"));
  const double radius = cfg.real("mesh.radius");
  const double vred = cfg.real("membrane.reduced_volume");
  const auto mesh_t0 = std::chrono::steady_clock::now();
  SurfaceMesh sphere = make_sphere_mesh(nodes, radius, [&](int it, int of) {
    if (nodes < 20000) return;  // a second or less: no progress lines
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - mesh_t0).count();
    std::printf("mesh: relaxing %d nodes on the sphere, iteration %d/%d, %.1f s, ETA %.0f s\n", nodes, it, of, el,
                it > 0 ? el / it * (of - it) : 0.0);
    std::fflush(stdout);
  });
  auto topo = std::make_shared<const Topology>(sphere.topo);
  const MeshQuality q = mesh_quality(*topo, sphere.x);
  std::printf("mesh: %d nodes, %zu springs, %zu triangles (V-E+F = %d)\n", topo->num_nodes,
              topo->edges.size(), topo->triangles.size(), topo->euler_characteristic());
  std::printf("mesh: edge length min %.4f mean %.4f max %.4f um, smallest angle %.2f deg\n", q.edge_min,
              q.edge_mean, q.edge_max, q.min_angle_deg);

  const MembraneModuli mod = shapegen::moduli_from_config(cfg);
  const auto set = shapegen::parse_membrane_set(cfg.string("membrane.model"));
  shapegen::MinimizerOptions opt;
  opt.start = cfg.string("minimizer.start");
  opt.max_evaluations = static_cast<int>(cfg.integer("minimizer.max_evaluations"));
  opt.ftol_rel = cfg.real("minimizer.ftol_rel");
  opt.xtol_abs = cfg.real("minimizer.xtol_abs");
  opt.progress_every = static_cast<int>(cfg.integer("minimizer.progress_every"));
  // seed: the reference from the sphere, minimised from the start shape; physiological: the
  // seed set's discocyte first, then its stress-free reference, relaxed from it
  MembraneReference ref = MembraneReference::from_sphere(*topo, sphere.x, vred);
  Points x0 = shapegen::initial_shape(sphere.x, opt.start, vred);
  if (set == shapegen::MembraneSet::physiological) {
    std::printf("membrane set physiological: stage 1, the seed set's discocyte (the stress-free reference)\n");
    const auto disc = shapegen::seed_discocyte(topo, sphere.x, vred, opt, &std::cout);
    const DiscShape d1 = analyse_disc(*topo, disc.x);
    std::printf("stage 1: %s after %d evaluations; diameter %.3f um, %s\n", disc.stop_reason.c_str(), disc.evaluations,
                d1.diameter, d1.is_biconcave() ? "biconcave" : "NOT biconcave");
    if (!d1.is_biconcave())
      throw std::runtime_error("the seed set's rest shape is not biconcave: no stress-free reference (mesh.nodes, "
                               "membrane.reduced_volume, minimizer.*)");
    ref = shapegen::stress_free_reference(*topo, disc.x);
    x0 = disc.x;
  }
  std::printf("reference (%s): A0 = %.4f um^2, V0 = %.4f um^3, bending %s (kappa = %.4e J, c = %.5f um), springs %s "
              "(shear modulus %.4g uN/m)\n",
              set == shapegen::MembraneSet::physiological ? "stress-free discocyte" : "sphere", ref.A0, ref.V0,
              to_string(mod.bending).c_str(), mod.kappa() / J, mod.kappa_per_KB, to_string(mod.stretching).c_str(),
              mod.shear_modulus() / N_per_m * 1e6);

  Membrane membrane(topo, ref, mod);
  std::printf("minimising (NLopt LD_LBFGS) from the %s; energies in nN um (1e-15 J)\n",
              set == shapegen::MembraneSet::physiological ? "stage-1 discocyte" : (opt.start + " start").c_str());
  auto res = shapegen::minimize_rest_shape(membrane, x0, opt, &std::cout);
  std::printf("stopped: %s after %d evaluations, %.2f s\n", res.stop_reason.c_str(), res.evaluations, res.seconds);

  // A result that is not finite (moduli or a radius so large that the energies overflow) is no
  // rest shape: refused before anything is written
  if (!res.x.allFinite() || !std::isfinite(res.history.back().energy.total) ||
      !std::isfinite(res.history.back().max_force))
    throw std::runtime_error("the minimisation produced a non-finite shape or energy (energy " +
                             std::to_string(res.history.back().energy.total / J) +
                             " J); no output written: check the moduli (membrane.*) and mesh.radius");
  // Rest shape: centre it at the origin (translation does not change any energy).
  res.x.colwise() -= centroid(res.x);
  const DiscShape shape = analyse_disc(*topo, res.x);
  const auto& last = res.history.back();
  std::printf("shape: diameter %.3f um, max thickness %.3f um, centre thickness %.3f um (ratio %.3f)\n",
              shape.diameter, shape.max_thickness, shape.center_thickness,
              shape.center_thickness / shape.max_thickness);
  std::printf("shape: dimple top %.3f um, bottom %.3f um, mirror mismatch %.3f um, outer radius variation %.2f%%\n",
              shape.dimple_top, shape.dimple_bottom, shape.mirror_mismatch, 100 * shape.outer_radius_variation);
  std::printf("shape: V/V0 %.4f, A/A0 %.5f, max|F| %.3e N -> %s\n", last.volume_ratio, last.area_ratio,
              last.max_force / N, shape.is_biconcave() ? "biconcave discocyte" : "NOT biconcave");

  const MembraneFileData d = shapegen::membrane_file_data(membrane, sphere.x, res.x, radius, vred, version_string(),
                                                           cfg.to_toml());
  // The membrane file is replaced only when its cells change (write_membrane_file_if_changed):
  // a rebuilt shapegen (a new version string) that makes the same cells keeps it, and its time
  // stamp, so that make does not rerun what depends on it (pipelines/s0/s0.mk).
  const std::string h5 = base.string() + ".h5";
  const MembraneWriteResult w = write_membrane_file_if_changed(h5, d);
  const bool kept = w.action == MembraneWriteResult::Action::kept;
  if (kept)
    std::printf("%s: kept, with its time stamp: the same cells as this run's (membrane digest %s: topology, "
                "rest shape, reference, moduli); made by %s\n",
                h5.c_str(), w.digest.c_str(), w.version.c_str());
  else if (w.action == MembraneWriteResult::Action::replaced)
    std::printf("%s: replaced: %s\n", h5.c_str(), w.reason.c_str());
  const Provenance now{d.version, d.config_toml}, old{w.version, w.config_toml};
  const Provenance* same = kept ? &old : nullptr;

  // VTK surface with per-node force and energy density, per-triangle area strain.
  Points f(3, res.x.cols());
  membrane.forces(res.x, f);
  std::vector<double> force(f.data(), f.data() + f.size());
  for (auto& v : force) v /= N;
  std::vector<double> dens = membrane.node_energy_density(res.x);
  for (auto& v : dens) v /= J / (um * um) / 1e12;  // J/m^2
  const auto areas = triangle_areas(*topo, res.x);
  std::vector<double> strain(areas.size());
  for (size_t t = 0; t < areas.size(); ++t) strain[t] = areas[t] / ref.triangle_area[t] - 1.0;
  std::vector<std::string> wrote{kept ? std::string() : h5}, unchanged{kept ? h5 : std::string()};
  auto beside = [&](const std::string& path, const std::function<void(const std::string&, const Provenance&)>& make) {
    (write_beside(path, same, now, make) ? wrote : unchanged).push_back(path);
  };
  beside(base.string() + ".vtp", [&](const std::string& p, const Provenance& v) {
    vtk::write_surface(p, *topo, res.x, {{"force_N", 3, force}, {"energy_density_J_per_m2", 1, dens}},
                       {{"area_strain", 1, strain}}, {v.version, v.config_toml, 0.0});
  });
  beside(base.string() + "_energy.csv", [&](const std::string& p, const Provenance& v) {
    io::write_text_file(p, energy_csv(res.history, v.version));
  });
  beside(base.string() + "_profile.csv", [&](const std::string& p, const Provenance& v) {
    io::write_text_file(p, profile_csv(shape, "shapegen rest-shape profile (" + to_string(mod.bending) +
                                                  " bending); " + v.version));
  });
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& p : v)
      if (!p.empty()) s += (s.empty() ? "" : ", ") + p;
    return s;
  };
  if (!list(wrote).empty()) std::printf("wrote %s\n", list(wrote).c_str());
  if (!list(unchanged).empty()) std::printf("unchanged, kept: %s\n", list(unchanged).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return run_config_tool(argc, argv,
                         {"shapegen",
                          "shapegen: minimise the spring-network membrane energy of a triangulated sphere to the RBC "
                          "rest shape.",
                          "membrane.bending=published", &shapegen::schema()},
                         [](const config::Config& given) {
                           config::Config cfg = given;
                           // the set's values, echoed into the outputs; a given key that departs from the set is said
                           for (const auto& line : shapegen::apply_membrane_set(cfg))
                             std::printf("membrane.model = physiological: %s\n", line.c_str());
                           return run(cfg);
                         });
}
