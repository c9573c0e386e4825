// stretch: S7, optical-tweezers stretching of one membrane (issue #14). Reads a shapegen
// membrane file, pulls two bead contacts apart with a list of forces, minimises the membrane
// energy with the beads' work at each force (each from the previous shape) and writes the
// force-extension table (CSV, Markdown) and the stretched shapes (.vtp + .pvd). See README.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "rbc/config.hpp"
#include "rbc/config_tool.hpp"
#include "rbc/io.hpp"
#include "rbc/measures.hpp"
#include "rbc/membrane_file.hpp"
#include "rbc/units.hpp"
#include "rbc/version.hpp"
#include "rbc/vtk_writer.hpp"
#include "schema.hpp"
#include "stretching.hpp"

namespace fs = std::filesystem;
using namespace rbc;

namespace {

struct Provenance {
  std::string version, membrane_file, membrane_digest, config_toml;
  double mu;          // lattice shear modulus of the file's K_S, N/m
  double compliance;  // small-force estimate, um/pN
  size_t plus, minus;
};

std::string table_csv(const stretch::StretchResult& r, const Provenance& p) {
  std::ostringstream s;
  s.precision(10);
  s << "# stretch (S7) force-extension; " << p.version << "; membrane " << p.membrane_file << " (sha256 "
    << p.membrane_digest << "); bead nodes " << p.plus << " + " << p.minus << "; lattice shear modulus mu = "
    << p.mu << " N/m; linear estimate d(axial)/dF = " << p.compliance << " um/pN; energies in J\n";
  s << "force_pN,axial_um,transverse_um,bead_distance_um,A_over_A0,V_over_V0,total_J";
  for (const auto& n : r.rows.front().energy.names) s << ',' << n << "_J";
  s << ",evaluations,max_residual_pN,stop_reason\n";
  for (const auto& row : r.rows) {
    s << row.force / (units::N * 1e-12) << ',' << row.axial << ',' << row.transverse << ',' << row.bead_distance << ','
      << row.area_ratio << ',' << row.volume_ratio << ',' << row.energy.total / units::J;
    for (double v : row.energy.values) s << ',' << v / units::J;
    s << ',' << row.evaluations << ',' << row.max_residual / (units::N * 1e-12) << ",\"" << row.stop_reason << "\"\n";
  }
  return s.str();
}

std::string table_md(const stretch::StretchResult& r, const Provenance& p) {
  std::ostringstream s;
  char buf[512];
  s << "# Stretching (S7): force-extension\n\n"
    << "Membrane `" << p.membrane_file << "`; " << p.version << ". Bead contacts: " << p.plus << " and " << p.minus
    << " nodes. Lattice shear modulus of the file's K_S: mu = sqrt(3) K_S / 4 = " << p.mu * 1e6
    << " uN/m; small-force estimate d(axial)/dF = " << p.compliance << " um/pN. Energies in 1e-18 J.\n\n";
  s << "| F (pN) | axial (um) | transverse (um) | A/A0 | V/V0 | E total";
  for (const auto& n : r.rows.front().energy.names) s << " | " << n;
  s << " |\n|---|---|---|---|---|---";
  for (size_t i = 0; i < r.rows.front().energy.names.size(); ++i) s << "|---";
  s << "|\n";
  const double aJ = units::J * 1e-18;
  for (const auto& row : r.rows) {
    std::snprintf(buf, sizeof buf, "| %.1f | %.3f | %.3f | %.4f | %.4f | %.4g", row.force / (units::N * 1e-12),
                  row.axial, row.transverse, row.area_ratio, row.volume_ratio, row.energy.total / aJ);
    s << buf;
    for (double v : row.energy.values) {
      std::snprintf(buf, sizeof buf, " | %.4g", v / aJ);
      s << buf;
    }
    s << " |\n";
  }
  return s.str();
}

int run(const config::Config& cfg) {
  using namespace units;
  const double pN = N * 1e-12;
  const std::string dir = cfg.string("output.dir"), name = cfg.string("output.name");
  if (name.empty() || name.find('/') != std::string::npos)
    throw config::ConfigError("key 'output.name': expected a file base name without '/', got \"" + name + "\"");
  const std::string mf = cfg.string("input.membrane");
  const MembraneFileData file = read_membrane_file(mf);
  const io::OutputDir out_dir(dir);  // removed again if the run is refused before it writes
  const io::DirLock lock(dir);  // one writer per output directory
  if (const int n = io::remove_stale_temporaries(dir))
    std::printf("removed %d temporaries left by a killed run in %s\n", n, dir.c_str());

  auto topo = std::make_shared<const Topology>(file.topo);
  const Membrane membrane(topo, file.ref, file.moduli);
  const stretch::Frame frame = stretch::disc_frame(*topo, file.rest);
  const stretch::Patches patches = stretch::contact_patches(file.rest, frame, cfg.real("load.contact_diameter"));
  const auto forces = stretch::force_list(cfg.real("load.force_max") * pN, static_cast<int>(cfg.integer("load.steps")));

  Provenance prov{version_string(), mf, io::file_digest(mf), cfg.to_toml(), 0, 0, patches.plus.size(), patches.minus.size()};
  const double mu = file.moduli.shear_modulus();  // sqrt(3) K_S / 4 (harmonic) or mu0 (wlc-pow)
  prov.mu = mu / N_per_m;
  prov.compliance = stretch::linear_axial_compliance(mu, extent(file.rest, frame.pull),
                                                    cfg.real("load.contact_diameter") / 2) * pN;
  std::printf("membrane %s: %d nodes, %s springs (shear modulus %.4g uN/m), A0 %.3f um^2, V0 %.3f um^3\n",
              mf.c_str(), topo->num_nodes, to_string(file.moduli.stretching).c_str(), prov.mu * 1e6, file.ref.A0,
              file.ref.V0);
  std::printf("beads: %zu + %zu nodes within %.3g um of the ends along (%.3f %.3f %.3f); %zu forces up to %.4g pN\n",
              patches.plus.size(), patches.minus.size(), cfg.real("load.contact_diameter") / 2, frame.pull.x(),
              frame.pull.y(), frame.pull.z(), forces.size(), forces.back() / pN);
  std::printf("small-force estimate (two flat incompressible faces, point-like contacts): d(axial)/dF = %.4g um/pN\n", prov.compliance);

  shapegen::MinimizerOptions opt;
  opt.max_evaluations = static_cast<int>(cfg.integer("minimizer.max_evaluations"));
  opt.ftol_rel = cfg.real("minimizer.ftol_rel");
  opt.xtol_abs = cfg.real("minimizer.xtol_abs");
  opt.progress_every = static_cast<int>(cfg.integer("minimizer.progress_every"));
  const double force_tol = cfg.real("minimizer.force_tol") * pN;

  // One force at a time, so that progress shows and each shape starts from the previous one.
  stretch::StretchResult res;
  Points x = file.rest;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t k = 0; k < forces.size(); ++k) {
    auto one = stretch::stretch_series(membrane, x, frame, patches, {forces[k]}, opt, force_tol,
                                       k == 0 ? 0.0 : forces[k - 1],
                                       opt.progress_every > 0 ? &std::cout : nullptr);
    x = one.shapes.back();
    const auto& row = one.rows.back();
    // a shape or measure that is not finite is no result: refused before anything is written
    if (!x.allFinite() || !std::isfinite(row.axial) || !std::isfinite(row.transverse) ||
        !std::isfinite(row.area_ratio) || !std::isfinite(row.volume_ratio))
      throw std::runtime_error("force " + std::to_string(k + 1) + " (" + std::to_string(row.force / pN) +
                               " pN): the minimisation produced a non-finite shape or measure; no output written: "
                               "check load.force_max and the membrane file's moduli");
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("force %zu/%zu  F %7.2f pN  axial %.3f um  transverse %.3f um  A/A0 %.4f  V/V0 %.4f  "
                "%d evaluations, residual %.2g pN%s  %.1f s, ETA %.0f s\n",
                k + 1, forces.size(), row.force / pN, row.axial, row.transverse, row.area_ratio, row.volume_ratio,
                row.evaluations, row.max_residual / pN,
                row.max_residual > force_tol ? " NOT CONVERGED" : "", el, el / (k + 1) * (forces.size() - k - 1));
    std::fflush(stdout);
    res.rows.push_back(row);
    res.shapes.push_back(x);
  }

  const fs::path base = fs::path(dir) / name;
  std::vector<vtk::PvdEntry> pvd;
  for (size_t k = 0; k < forces.size(); ++k) {
    const stretch::BeadLoad load(patches, frame.pull, forces[k]);
    const Points fb = load.force_field(topo->num_nodes);
    std::vector<double> bead(fb.data(), fb.data() + fb.size());
    for (auto& v : bead) v /= pN;
    std::vector<double> dens = membrane.node_energy_density(res.shapes[k]);
    for (auto& v : dens) v /= J / (um * um) / 1e12;  // J/m^2
    char file_name[64];
    std::snprintf(file_name, sizeof file_name, "_%03zu.vtp", k);
    const std::string vtp = name + file_name;
    vtk::write_surface((fs::path(dir) / vtp).string(), *topo, res.shapes[k],
                       {{"bead_force_pN", 3, bead}, {"energy_density_J_per_m2", 1, dens}}, {},
                       {prov.version, prov.config_toml, forces[k] / pN});
    pvd.push_back({forces[k] / pN, vtp});
  }
  vtk::write_pvd(base.string() + ".pvd", pvd);
  io::write_text_file(base.string() + ".csv", table_csv(res, prov));
  io::write_text_file(base.string() + ".md", table_md(res, prov));
  std::printf("wrote %s.csv, %s.md, %s.pvd and %zu shapes %s_NNN.vtp (the .pvd's time is the force in pN)\n",
              base.c_str(), base.c_str(), base.c_str(), forces.size(), base.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return run_config_tool(argc, argv,
                         {"stretch",
                          "stretch: optical-tweezers stretching (S7) of a shapegen membrane: force-extension curve.",
                          "input.membrane=results/s0/rbc.h5", &stretch::schema()},
                         run);
}
