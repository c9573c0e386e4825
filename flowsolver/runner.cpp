#include "runner.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "rbc/h5.hpp"
#include "rbc/measures.hpp"
#include "rbc/io.hpp"
#include "rbc/units.hpp"
#include "rbc/version.hpp"

namespace rbc::flow {
namespace fs = std::filesystem;
using namespace units;

namespace {

// The only process-wide state: the signal flag (a handler can do nothing else safely).
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) { g_signal = s; }

std::string pvd_to_string(const std::vector<vtk::PvdEntry>& entries) {
  std::ostringstream s;
  s.precision(17);
  for (const auto& e : entries) s << e.time << ' ' << e.file << '\n';
  return s.str();
}

std::vector<vtk::PvdEntry> pvd_from_string(const std::string& text) {
  std::vector<vtk::PvdEntry> v;
  std::istringstream s(text);
  double t;
  std::string file;
  while (s >> t >> file) v.push_back({t, file});
  return v;
}

// The one list of per-cell diagnostic columns: CSV, cells.h5 and the checkpoint all use it.
// Values are in output units (energies in J); energy terms follow the fixed columns.
struct CellColumn {
  std::string name, csv, unit;
  double (*get)(const CellRow&);
  void (*set)(CellRow&, double);
};

const std::vector<CellColumn>& cell_columns() {
  static const std::vector<CellColumn> c = {
      {"time", "time_ms", "ms", [](const CellRow& r) { return r.time; }, [](CellRow& r, double v) { r.time = v; }},
      {"cell", "cell", "1", [](const CellRow& r) { return double(r.cell); }, [](CellRow& r, double v) { r.cell = int(v); }},
      {"centroid_x", "x_um", "um", [](const CellRow& r) { return r.centroid(0); }, [](CellRow& r, double v) { r.centroid(0) = v; }},
      {"centroid_y", "y_um", "um", [](const CellRow& r) { return r.centroid(1); }, [](CellRow& r, double v) { r.centroid(1) = v; }},
      {"centroid_z", "z_um", "um", [](const CellRow& r) { return r.centroid(2); }, [](CellRow& r, double v) { r.centroid(2) = v; }},
      {"velocity_x", "vx_m_per_s", "m/s", [](const CellRow& r) { return r.velocity(0); }, [](CellRow& r, double v) { r.velocity(0) = v; }},
      {"velocity_y", "vy_m_per_s", "m/s", [](const CellRow& r) { return r.velocity(1); }, [](CellRow& r, double v) { r.velocity(1) = v; }},
      {"velocity_z", "vz_m_per_s", "m/s", [](const CellRow& r) { return r.velocity(2); }, [](CellRow& r, double v) { r.velocity(2) = v; }},
      {"DI", "DI", "1", [](const CellRow& r) { return r.DI; }, [](CellRow& r, double v) { r.DI = v; }},
      {"area_ratio", "A_over_A0", "1", [](const CellRow& r) { return r.area_ratio; }, [](CellRow& r, double v) { r.area_ratio = v; }},
      {"volume_ratio", "V_over_V0", "1", [](const CellRow& r) { return r.volume_ratio; }, [](CellRow& r, double v) { r.volume_ratio = v; }},
      {"Eb_over_Kb", "Eb_over_Kb_um", "um", [](const CellRow& r) { return r.Eb_over_Kb; }, [](CellRow& r, double v) { r.Eb_over_Kb = v; }},
      {"energy_total", "E_total_J", "J", [](const CellRow& r) { return r.energy.total / units::J; },
       [](CellRow& r, double v) { r.energy.total = v * units::J; }},
      {"wrong_side", "wrong_side", "1 (-1: not counted)", [](const CellRow& r) { return double(r.wrong_side); },
       [](CellRow& r, double v) { r.wrong_side = long(v); }},
  };
  return c;
}

constexpr const char* kCheckpointSchema = "rbc-flow-checkpoint";
constexpr std::int64_t kCheckpointVersion = 1;

template <class T>
std::vector<std::int64_t> to_i64(const std::vector<T>& v) {
  return std::vector<std::int64_t>(v.begin(), v.end());
}

}  // namespace

Runner::Runner(const config::Config& cfg, std::ostream& log) : log_(log) {
  dir_ = cfg.string("run.output_dir");
  io::ensure_writable_dir(dir_);
  scene_ = build_scene(cfg, true, particles_, log_);
  // the resolved scene (every key, overrides applied): `flowsolver scene.toml` reruns it
  io::write_text_file((fs::path(dir_) / "scene.toml").string(),
                      "# resolved scene of this run; " + version_string() + "\n" + cfg.to_toml());
  {
    size_t wall = 0;
    for (size_t i = 0; i < particles_.size(); ++i) wall += particles_.is_wall(i);
    log_ << "particles: " << particles_.size() - wall << " moving, " << wall << " wall\n";
  }
  setup_solver(false);
  if (scene_.query) {
    const Topology t = Topology::from_triangles(static_cast<int>(scene_.surface.x.cols()), scene_.surface.triangles);
    vtk::write_surface((fs::path(dir_) / "wall.vtp").string(), t, scene_.surface.x, {},
                       {{"cap", 1, std::vector<double>(scene_.surface.cap.begin(), scene_.surface.cap.end())}},
                       {version_string(), cfg.to_toml(), 0.0});
  }
  sample();
  write_outputs();
}

void Runner::setup_solver(bool resume) {
  const int threads = static_cast<int>(scene_.cfg.integer("run.threads"));
  if (threads > 0) omp_set_num_threads(threads);
  solver_ = std::make_unique<SphSolver>(particles_, scene_.box, scene_.sph);
  if (scene_.cells) {
    scene_.cells->reindex(particles_);
    solver_->external_forces = [this](sph::ParticleSet& p) { scene_.cells->apply_forces(p, scene_.box); };
    solver_->on_reorder = [this](const std::vector<std::uint32_t>&) { scene_.cells->reindex(particles_); };
  }
  solver_->initialize(resume);
}

double Runner::kinetic_energy() const {
  double e = 0;
  for (size_t i = 0; i < particles_.size(); ++i)
    if (!particles_.is_wall(i))
      e += 0.5 * particles_.m[i] *
           (particles_.vx[i] * particles_.vx[i] + particles_.vy[i] * particles_.vy[i] + particles_.vz[i] * particles_.vz[i]);
  return e;
}

double Runner::flow_rate_mean() const {
  double q = 0;
  for (size_t i = 0; i < particles_.size(); ++i)
    if (!particles_.is_wall(i)) q += particles_.m[i] / particles_.rho[i] * particles_.vx[i];
  return q / scene_.flow_length;
}

// Q at the section: sum of V v_x weighted by a hat function of half-width 2 dp around the
// plane (integral 1). A box of width dp would jump each time a particle enters or leaves it.
double Runner::flow_rate_section() const {
  const double w = 2.0 * scene_.sph.dp;
  double q = 0;
  for (size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.is_wall(i)) continue;
    const double d = std::abs(scene_.box.wrap_delta(0, particles_.x[i] - scene_.section_x));
    if (d < w) q += particles_.m[i] / particles_.rho[i] * particles_.vx[i] * (1.0 - d / w) / w;
  }
  return q;
}

size_t Runner::escaped_count() const {
  size_t n = 0;
#pragma omp parallel for reduction(+ : n)
  for (size_t i = 0; i < particles_.size(); ++i)
    if (!particles_.is_wall(i) && scene_.escaped(particles_.x[i], particles_.y[i], particles_.z[i])) ++n;
  return n;
}

void Runner::sample() {
  const auto& st = solver_->stats();
  series_.time.push_back(solver_->time / ms);
  series_.step.push_back(static_cast<double>(solver_->steps));
  series_.dt.push_back(solver_->next_dt());
  series_.kinetic_energy.push_back(kinetic_energy() / J);
  series_.flow_rate_section.push_back(flow_rate_section() * ms);
  series_.flow_rate_mean.push_back(flow_rate_mean() * ms);
  series_.max_density_error.push_back(st.max_density_error);
  series_.max_speed.push_back(st.max_speed);
  if (scene_.cells) sample_cells(false);
  const double si = scene_.cfg.real("run.series_interval") > 0 ? scene_.cfg.real("run.series_interval") * ms
                                                                : 0.1 * scene_.cfg.real("run.output_interval") * ms;
  next_sample_ = solver_->time + si;
}

void Runner::write_series() {
  const fs::path path = fs::path(dir_) / "flow.h5";
  io::AtomicFile af(path);
  {
    auto f = h5::File::create(af.tmp_path());
    f.attr("program", std::string("flowsolver"));
    f.attr("version", version_string());
    f.attr("scene", scene_.cfg.to_toml());
    auto g = f.create_group("timeseries");
    series_.for_each_column([&](const char* name, const std::vector<double>& v, const char* unit) { g.write(name, v, 0, unit); });
    g.attr("section_x_um", scene_.section_x);
  }
  af.commit();
}

void Runner::write_outputs() {
  const size_t esc = escaped_count();
  if (esc > 0) {
    std::ostringstream s;
    s << "step " << solver_->steps << " (t = " << solver_->time / ms << " ms): " << esc
      << " fluid particles escaped the walls";
    message_ = s.str();
  }
  if (scene_.cells) {
    sample_cells(true);
    write_cells();
  }
  write_series();
  last_output_ = solver_->time;
  next_output_ = solver_->time + scene_.cfg.real("run.output_interval") * ms;
  if (!scene_.cfg.boolean("run.vtk")) return;
  const auto& p = particles_;
  const bool moving_walls = scene_.channel && scene_.channel->plate_velocity != 0;
  std::vector<size_t> sel;
  for (size_t i = 0; i < p.size(); ++i)
    if (!p.is_wall(i) || moving_walls) sel.push_back(i);
  Points x(3, static_cast<long>(sel.size()));
  std::vector<double> vel(3 * sel.size()), pres(sel.size()), dens(sel.size()), spec(sel.size()), id(sel.size()), cell(sel.size());
  for (size_t k = 0; k < sel.size(); ++k) {
    const size_t i = sel[k];
    x.col(static_cast<long>(k)) << p.x[i], p.y[i], p.z[i];
    vel[3 * k] = p.vx[i];
    vel[3 * k + 1] = p.vy[i];
    vel[3 * k + 2] = p.vz[i];
    pres[k] = p.p[i] / Pa;
    dens[k] = p.rho[i] / kg_per_m3;
    spec[k] = p.species[i];
    id[k] = static_cast<double>(p.id[i]);
    cell[k] = p.cell[i];
  }
  char name[64];
  std::snprintf(name, sizeof name, "particles_%06ld.vtu", output_index_++);
  vtk::write_points((fs::path(dir_) / name).string(), x,
                    {{"velocity_m_per_s", 3, vel}, {"pressure_Pa", 1, pres}, {"density_kg_per_m3", 1, dens},
                     {"species", 1, spec}, {"id", 1, id}, {"cell", 1, cell}},
                    {version_string(), scene_.cfg.to_toml(), solver_->time / ms});
  pvd_.push_back({solver_->time / ms, name});
  vtk::write_pvd((fs::path(dir_) / "particles.pvd").string(), pvd_);
  if (!moving_walls && output_index_ == 1) {
    std::vector<size_t> w;
    for (size_t i = 0; i < p.size(); ++i)
      if (p.is_wall(i)) w.push_back(i);
    Points xw(3, static_cast<long>(w.size()));
    for (size_t k = 0; k < w.size(); ++k) xw.col(static_cast<long>(k)) << p.x[w[k]], p.y[w[k]], p.z[w[k]];
    vtk::write_points((fs::path(dir_) / "wall_particles.vtu").string(), xw, {}, {version_string(), scene_.cfg.to_toml(), 0});
  }
}

long Runner::wrong_side_count(size_t c, const Points& x) const {
  const auto& cells = *scene_.cells;
  WallSurface ws{x, cells.file().topo.triangles, std::vector<std::uint8_t>(cells.file().topo.triangles.size(), 0)};
  const SurfaceQuery q(ws);
  const Eigen::Vector3d lo = x.rowwise().minCoeff(), hi = x.rowwise().maxCoeff();
  long n = 0;
  for (size_t i = 0; i < particles_.size(); ++i) {
    const auto s = static_cast<sph::Species>(particles_.species[i]);
    const bool own_cyt = s == sph::Species::cytoplasm && particles_.cell[i] == static_cast<std::int32_t>(c);
    if (s != sph::Species::plasma && !own_cyt) continue;
    // unwrap next to the cell
    const double px = x(0, 0) + scene_.box.wrap_delta(0, particles_.x[i] - x(0, 0));
    const double py = x(1, 0) + scene_.box.wrap_delta(1, particles_.y[i] - x(1, 0));
    const double pz = x(2, 0) + scene_.box.wrap_delta(2, particles_.z[i] - x(2, 0));
    const bool in_box = px >= lo(0) && px <= hi(0) && py >= lo(1) && py <= hi(1) && pz >= lo(2) && pz <= hi(2);
    if (own_cyt) n += !in_box || !q.inside(px, py, pz);
    else if (in_box) n += q.inside(px, py, pz);
  }
  return n;
}

void Runner::sample_cells(bool count_wrong_side) {
  const auto& cells = *scene_.cells;
  const auto& topo = cells.file().topo;
  for (size_t c = 0; c < cells.count(); ++c) {
    const Points x = cells.positions(particles_, scene_.box, c);
    Points vel(3, x.cols());
    cells.velocities(particles_, c, vel);
    const Eigen::Vector3d v = vel.rowwise().mean();
    const double DI = scene_.channel ? deformation_index(x, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY())
                                     : capillary_deformation_index(x, Eigen::Vector3d::UnitX());
    // path tracking: crossings and blocking
    if (tracks_.size() != cells.count()) {
      tracks_.assign(cells.count(), {});
      for (size_t k = 0; k < cells.count(); ++k) tracks_[k].x = centroid(cells.positions(particles_, scene_.box, k))(0);
    }
    auto& tr = tracks_[c];
    const double t = solver_->time / ms, xc = centroid(x)(0);
    const double x_new = tr.x + scene_.box.wrap_delta(0, xc - tr.x);
    if (tr.t_narrowest < 0 && tr.x < scene_.section_x && x_new >= scene_.section_x) tr.t_narrowest = t;
    if (tr.t_outlet < 0 && x_new >= scene_.flow_length) tr.t_outlet = t;
    tr.x = x_new;
    const double blocked_speed = scene_.cfg.real("cells.blocked_speed");
    if (v(0) < blocked_speed && t > 0) {
      if (tr.slow_since < 0) tr.slow_since = t;
      if (tr.t_blocked < 0 && t - tr.slow_since >= scene_.cfg.real("cells.blocked_time")) tr.t_blocked = t;
    } else {
      tr.slow_since = -1;
      tr.t_blocked = -1;
    }
    CellRow row{solver_->time / ms, static_cast<int>(c) + 1, centroid(x), v, DI,
                surface_area(topo, x) / cells.file().ref.A0, enclosed_volume(topo, x) / cells.rest_volume(),
                normalized_bending_energy(topo, x, cells.file().ref.rest_angle), cells.membrane(c).energies(x),
                count_wrong_side ? wrong_side_count(c, x) : -1};
    cell_rows_.push_back(row);
  }
}

void Runner::write_cells() {
  const auto& cells = *scene_.cells;
  // CSV of every sample so far
  std::ostringstream s;
  s.precision(10);
  s << "# flowsolver per-cell diagnostics; " << version_string() << "\n";
  s << "# cell 1 is the one nearest the constriction; energies in J; V/V0 relative to the rest shape's volume\n";
  if (scene_.channel)
    s << "# shear channel: shear rate " << scene_.shear_rate() * 1e6 << " 1/s, shear stress "
      << scene_.shear_rate() * scene_.sph.species[0].mu / Pa << " Pa; DI = extent along x / extent along y\n";
  const auto& cols = cell_columns();
  const std::vector<std::string> terms = cell_rows_.empty() ? std::vector<std::string>{} : cell_rows_.front().energy.names;
  for (size_t k = 0; k < cols.size(); ++k) s << (k ? "," : "") << cols[k].csv;
  for (const auto& n : terms) s << ",E_" << n << "_J";
  s << '\n';
  for (const auto& r : cell_rows_) {
    for (size_t k = 0; k < cols.size(); ++k) s << (k ? "," : "") << cols[k].get(r);
    for (double e : r.energy.values) s << ',' << e / J;
    s << '\n';
  }
  io::write_text_file((fs::path(dir_) / "cells.csv").string(), s.str());
  {
    std::ostringstream e;
    e.precision(10);
    e << "# flowsolver cell events (ms; -1: not yet); " << version_string() << "\n";
    e << "# narrowest section at x = " << scene_.section_x << " um, outlet at x = " << scene_.flow_length
      << " um (along the path); blocked: axial velocity below " << scene_.cfg.real("cells.blocked_speed")
      << " m/s for " << scene_.cfg.real("cells.blocked_time") << " ms\n";
    e << "cell,x_path_um,t_narrowest_ms,t_outlet_ms,t_blocked_ms\n";
    for (size_t c = 0; c < tracks_.size(); ++c)
      e << c + 1 << ',' << tracks_[c].x << ',' << tracks_[c].t_narrowest << ',' << tracks_[c].t_outlet << ','
        << tracks_[c].t_blocked << '\n';
    io::write_text_file((fs::path(dir_) / "cell_events.csv").string(), e.str());
  }
  // the same as HDF5
  {
    io::AtomicFile af(fs::path(dir_) / "cells.h5");
    {
      auto f = h5::File::create(af.tmp_path());
      f.attr("program", std::string("flowsolver"));
      f.attr("version", version_string());
      f.attr("scene", scene_.cfg.to_toml());
      if (scene_.channel) {  // S1: strain = shear rate x time
        f.attr("shear_rate_per_s", scene_.shear_rate() * 1e6);
        f.attr("shear_stress_Pa", scene_.shear_rate() * scene_.sph.species[0].mu / Pa);
      }
      auto g = f.create_group("cells");
      for (const auto& col : cols) {
        std::vector<double> v;
        for (const auto& r : cell_rows_) v.push_back(col.get(r));
        g.write(col.name, v, 0, col.unit);
      }
      for (size_t k = 0; k < terms.size(); ++k) {
        std::vector<double> v;
        for (const auto& r : cell_rows_) v.push_back(r.energy.values[k] / J);
        g.write("energy_" + terms[k], v, 0, "J");
      }
      std::vector<double> tn, to, tb, xp;
      for (const auto& tr : tracks_) {
        tn.push_back(tr.t_narrowest); to.push_back(tr.t_outlet); tb.push_back(tr.t_blocked); xp.push_back(tr.x);
      }
      auto ev = f.create_group("events");
      ev.write("t_narrowest", tn, 0, "ms (-1: not yet)");
      ev.write("t_outlet", to, 0, "ms (-1: not yet)");
      ev.write("t_blocked", tb, 0, "ms (-1: not blocked)");
      ev.write("x_path", xp, 0, "um");
    }
    af.commit();
  }
  // membranes of all cells in one surface file
  const auto& topo = cells.file().topo;
  const long N = topo.num_nodes;
  const long nc = static_cast<long>(cells.count());
  Points x(3, N * nc);
  std::vector<Triangle> tris;
  std::vector<double> cid(N * nc), vel(3 * N * nc), frc(3 * N * nc), dens(N * nc);
  for (long c = 0; c < nc; ++c) {
    const Points xc = cells.positions(particles_, scene_.box, static_cast<size_t>(c));
    Points vc(3, N), fc(3, N);
    cells.velocities(particles_, static_cast<size_t>(c), vc);
    cells.membrane(static_cast<size_t>(c)).forces(xc, fc);
    const auto ed = cells.membrane(static_cast<size_t>(c)).node_energy_density(xc);
    for (long n = 0; n < N; ++n) {
      x.col(c * N + n) = xc.col(n);
      cid[c * N + n] = static_cast<double>(c + 1);
      for (int k = 0; k < 3; ++k) {
        vel[3 * (c * N + n) + k] = vc(k, n);
        frc[3 * (c * N + n) + k] = fc(k, n) / units::N;
      }
      dens[c * N + n] = ed[n] / J * 1e12;
    }
    for (auto t : topo.triangles) tris.push_back({t[0] + static_cast<int>(c * N), t[1] + static_cast<int>(c * N), t[2] + static_cast<int>(c * N)});
  }
  const Topology all = Topology::from_triangles(static_cast<int>(N * nc), tris);
  char name[64];
  std::snprintf(name, sizeof name, "cells_%06zu.vtp", cells_pvd_.size());
  vtk::write_surface((fs::path(dir_) / name).string(), all, x,
                     {{"cell_id", 1, cid}, {"velocity_m_per_s", 3, vel}, {"force_N", 3, frc}, {"energy_density_J_per_m2", 1, dens}},
                     {}, {version_string(), scene_.cfg.to_toml(), solver_->time / ms});
  cells_pvd_.push_back({solver_->time / ms, name});
  vtk::write_pvd((fs::path(dir_) / "cells.pvd").string(), cells_pvd_);
}

void Runner::write_checkpoint(const std::string& path) {
  io::AtomicFile af(path);
  {
    auto f = h5::File::create(af.tmp_path());
    f.attr("schema", std::string(kCheckpointSchema));
    f.attr("schema_version", kCheckpointVersion);
    f.attr("version", version_string());
    f.attr("scene", scene_.cfg.to_toml());
    f.attr("time_us", solver_->time);
    f.attr("steps", static_cast<std::int64_t>(solver_->steps));
    f.attr("rebuilds", static_cast<std::int64_t>(solver_->rebuilds));
    f.attr("output_index", static_cast<std::int64_t>(output_index_));
    f.attr("next_output_us", next_output_);
    f.attr("next_sample_us", next_sample_);
    f.attr("next_checkpoint_us", next_checkpoint_);
    f.attr("pvd", pvd_to_string(pvd_));
    auto b = f.create_group("box");
    b.write("lo", std::vector<double>(scene_.box.lo.begin(), scene_.box.lo.end()), 0, "um");
    b.write("hi", std::vector<double>(scene_.box.hi.begin(), scene_.box.hi.end()), 0, "um");
    b.write("periodic", std::vector<std::int64_t>(scene_.box.periodic.begin(), scene_.box.periodic.end()), 0, "1");
    auto g = f.create_group("particles");
    particles_.for_each_field([&](const char* name, auto& v) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      if constexpr (std::is_same_v<T, double>) g.write(name, v, 0, "internal (um, us, pg)");
      else g.write(name, to_i64(v), 0, "1");
    });
    if (scene_.cells) {
      auto c = f.create_group("cells");
      std::vector<std::int64_t> ids;
      for (size_t k = 0; k < scene_.cells->count(); ++k)
        ids.insert(ids.end(), scene_.cells->node_ids(k).begin(), scene_.cells->node_ids(k).end());
      c.write("node_ids", ids, static_cast<size_t>(scene_.cells->nodes_per_cell()), "1");
      std::vector<double> tr;
      for (const auto& t : tracks_) tr.insert(tr.end(), {t.x, t.t_narrowest, t.t_outlet, t.slow_since, t.t_blocked});
      c.write("tracks", tr, 5, "um, ms, ms, ms, ms");
      // diagnostics so far: the cell columns, then the energy terms (J)
      const auto& cols = cell_columns();
      std::vector<double> rows;
      std::string names;
      for (const auto& r : cell_rows_) {
        for (const auto& col : cols) rows.push_back(col.get(r));
        for (double e : r.energy.values) rows.push_back(e / J);
      }
      if (!cell_rows_.empty())
        for (const auto& n : cell_rows_.front().energy.names) names += (names.empty() ? "" : ",") + n;
      c.write("rows", rows, cell_rows_.empty() ? 0 : cols.size() + cell_rows_.front().energy.values.size(), "cells.h5 units");
      c.attr("energy_names", names);
      c.attr("pvd", pvd_to_string(cells_pvd_));
    }
    auto s = f.create_group("series");
    series_.for_each_column([&](const char* name, const std::vector<double>& v, const char* unit) { s.write(name, v, 0, unit); });
  }
  af.commit();
}

std::unique_ptr<Runner> Runner::resume(const std::string& path, const std::vector<std::string>& overrides,
                                       std::ostream& log) {
  auto f = h5::File::open_read(path);
  if (!f.has_attr("schema") || f.attr_string("schema") != kCheckpointSchema)
    throw io::IoError(path + ": not a flowsolver checkpoint");
  if (f.attr_int("schema_version") != kCheckpointVersion)
    throw io::IoError(path + ": checkpoint schema version " + std::to_string(f.attr_int("schema_version")) +
                      ", this program reads " + std::to_string(kCheckpointVersion));
  for (const auto& o : overrides)
    if (o.rfind("run.", 0) != 0)
      throw config::ConfigError("command line override '" + o + "': only run.* keys may change on --resume");
  auto cfg = config::Config::from_string(schema(), f.attr_string("scene"), path + " (scene)");
  cfg.apply_overrides(overrides);
  std::unique_ptr<Runner> rp(new Runner(log));
  Runner& r = *rp;
  r.dir_ = cfg.string("run.output_dir");
  io::ensure_writable_dir(r.dir_);
  r.scene_ = build_scene(cfg, false, r.particles_, log);
  auto b = f.group("box");
  const auto lo = b.read_double("lo"), hi = b.read_double("hi");
  const auto per = b.read_int("periodic");
  for (int a = 0; a < 3; ++a) {
    r.scene_.box.lo[a] = lo[a];
    r.scene_.box.hi[a] = hi[a];
    r.scene_.box.periodic[a] = per[a] != 0;
  }
  auto g = f.group("particles");
  size_t n = 0;
  r.particles_.for_each_field([&](const char* name, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if constexpr (std::is_same_v<T, double>) v = g.read_double(name);
    else {
      const auto w = g.read_int(name);
      v.assign(w.begin(), w.end());
    }
    if (n == 0) n = v.size();
    if (v.size() != n) g.fail(std::string("field ") + name + " has the wrong length");
  });
  r.output_index_ = f.attr_int("output_index");
  r.next_output_ = f.attr_double("next_output_us");
  r.next_sample_ = f.attr_double("next_sample_us");
  r.next_checkpoint_ = f.attr_double("next_checkpoint_us");
  r.pvd_ = pvd_from_string(f.attr_string("pvd"));
  auto s = f.group("series");
  r.series_.for_each_column([&](const char* name, std::vector<double>& v, const char*) { v = s.read_double(name); });
  if (r.scene_.cells) {
    std::vector<size_t> dims;
    const auto ids = f.group("cells").read_int("node_ids", &dims);
    const size_t per = static_cast<size_t>(r.scene_.cells->nodes_per_cell());
    if (dims.size() != 2 || dims[1] != per || dims[0] != r.scene_.cells->count())
      throw io::IoError(path + ": /cells/node_ids does not match the scene's cells");
    std::vector<std::vector<std::int64_t>> v(dims[0]);
    for (size_t c = 0; c < dims[0]; ++c) v[c].assign(ids.begin() + c * per, ids.begin() + (c + 1) * per);
    r.scene_.cells->set_node_ids(std::move(v));
    auto cg = f.group("cells");
    const auto tr = cg.read_double("tracks");
    for (size_t k = 0; k + 4 < tr.size(); k += 5) r.tracks_.push_back({tr[k], tr[k + 1], tr[k + 2], tr[k + 3], tr[k + 4]});
    std::vector<std::string> names;
    {
      std::istringstream ns(cg.attr_string("energy_names"));
      std::string n;
      while (std::getline(ns, n, ',')) names.push_back(n);
    }
    std::vector<size_t> rd;
    const auto rows = cg.read_double("rows", &rd);
    const auto& cols = cell_columns();
    const size_t w = cols.size() + names.size();
    for (size_t k = 0; !names.empty() && k + w <= rows.size(); k += w) {
      CellRow row{};
      for (size_t i = 0; i < cols.size(); ++i) cols[i].set(row, rows[k + i]);
      row.energy.names = names;
      for (size_t i = 0; i < names.size(); ++i) row.energy.values.push_back(rows[k + cols.size() + i] * J);
      r.cell_rows_.push_back(row);
    }
    r.cells_pvd_ = pvd_from_string(cg.attr_string("pvd"));
  }
  r.setup_solver(true);
  r.solver_->time = f.attr_double("time_us");
  r.solver_->steps = f.attr_int("steps");
  r.solver_->rebuilds = f.attr_int("rebuilds");
  log << "resumed " << path << " at step " << r.solver_->steps << ", t = " << r.solver_->time / ms << " ms\n";
  return rp;
}

bool Runner::cells_stop() const {
  const std::string& w = scene_.cfg.string("run.stop_when");
  if (w == "end_time" || tracks_.empty()) return false;
  if (w == "first_cell_at_narrowest") return tracks_.front().t_narrowest >= 0;
  for (const auto& t : tracks_)
    if (t.t_outlet < 0 && t.t_blocked < 0) return false;
  return true;
}

RunStatus Runner::run() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto& cfg = scene_.cfg;
  const double t_end = scene_.end_time;
  const double ck = cfg.real("run.checkpoint_interval") * ms;
  const long max_steps = static_cast<long>(cfg.integer("run.max_steps"));
  const double progress_s = cfg.real("run.progress_interval");
  const std::string ckpath = (fs::path(dir_) / "checkpoint.h5").string();
  if (ck > 0 && next_checkpoint_ <= solver_->time) next_checkpoint_ = solver_->time + ck;
  size_t fluid = 0;
  for (size_t i = 0; i < particles_.size(); ++i) fluid += !particles_.is_wall(i);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last = t0;
  long last_steps = solver_->steps;
  double last_time = solver_->time;
  const long start_steps = solver_->steps;
  RunStatus status = RunStatus::finished;
  while (solver_->time < t_end - 1e-12 && (max_steps == 0 || solver_->steps - start_steps < max_steps)) {
    if (g_signal) {
      message_ = std::string("interrupted by ") + (g_signal == SIGINT ? "SIGINT" : "SIGTERM") + " at step " +
                 std::to_string(solver_->steps) + "; checkpoint written to " + ckpath;
      status = RunStatus::interrupted;
      break;
    }
    solver_->step();
    const auto& st = solver_->stats();
    if (!st.finite) {
      message_ = "unstable: non-finite velocity, acceleration or density at step " + std::to_string(solver_->steps);
      status = RunStatus::unstable;
      break;
    }
    if (st.max_density_error > scene_.max_density_error) {
      std::ostringstream s;
      s << "unstable: density error " << st.max_density_error << " exceeds sph.max_density_error "
        << scene_.max_density_error << " at step " << solver_->steps << " (t = " << solver_->time / ms << " ms)";
      message_ = s.str();
      status = RunStatus::unstable;
      break;
    }
    if (solver_->time >= next_sample_) sample();
    if (solver_->time >= next_output_) {
      write_outputs();
      if (!message_.empty()) {
        status = RunStatus::unstable;
        break;
      }
    }
    if (scene_.cells && cells_stop()) {
      message_ = "stop condition run.stop_when = " + scene_.cfg.string("run.stop_when") + " met at step " +
                 std::to_string(solver_->steps);
      std::fprintf(stdout, "%s\n", message_.c_str());
      message_.clear();
      break;
    }
    if (ck > 0 && solver_->time >= next_checkpoint_) {
      next_checkpoint_ = solver_->time + ck;
      write_checkpoint(ckpath);
    }
    const auto now = clock::now();
    if (std::chrono::duration<double>(now - last).count() >= progress_s) {
      const double wall = std::chrono::duration<double>(now - last).count();
      const double rate = fluid * double(solver_->steps - last_steps) / wall;
      const double sim_rate = (solver_->time - last_time) / wall;  // us per wall s
      const double eta = sim_rate > 0 ? (t_end - solver_->time) / sim_rate : 0;
      std::string cell;
      if (!tracks_.empty()) {
        char b[64];
        std::snprintf(b, sizeof b, "  cell 1 at x %.2f um", tracks_.front().x);
        cell = b;
      }
      std::fprintf(stdout, "step %8ld  t %.5f ms  dt %.3e us  %.2f M particle-steps/s  %.1f s/us  ETA %.0f s%s\n",
                   solver_->steps, solver_->time / ms, solver_->next_dt(), rate / 1e6, 1.0 / sim_rate, eta, cell.c_str());
      std::fflush(stdout);
      last = now;
      last_steps = solver_->steps;
      last_time = solver_->time;
    }
  }
  if (status != RunStatus::unstable && last_output_ != solver_->time) {
    sample();
    write_outputs();
    if (!message_.empty() && status == RunStatus::finished) status = RunStatus::unstable;
  } else {
    write_series();  // what was sampled so far stays readable
  }
  if (status != RunStatus::unstable) write_checkpoint(ckpath);
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  std::fprintf(stdout, "done: %ld steps, t = %.5f ms, %.1f s wall, %.2f M particle-steps/s (%zu fluid particles)\n",
               solver_->steps - start_steps, solver_->time / ms, wall,
               fluid * double(solver_->steps - start_steps) / wall / 1e6, fluid);
  return status;
}

}  // namespace rbc::flow
