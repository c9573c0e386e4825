#include "runner.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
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

// The first multiple of `interval` after t: samples and outputs stay on one time grid, also
// after a stop at an off-grid time and a resume to a later end time.
double next_on_grid(double t, double interval) {
  return (std::floor(t / interval * (1 + 1e-12)) + 1.0) * interval;
}

// The only process-wide state: the signal flag (a handler can do nothing else safely).
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) { g_signal = s; }

}  // namespace

void check_threads(const config::Config& cfg) {
  // run.threads = 0 takes OMP_NUM_THREADS (or the cores): bounded like the key, before the
  // runtime tries to start them (100000 threads: a segmentation fault with no message)
  if (cfg.integer("run.threads") == 0 && omp_get_max_threads() > kMaxThreads)
    throw config::ConfigError("key 'run.threads' = 0 takes OMP_NUM_THREADS, which asks for " +
                              std::to_string(omp_get_max_threads()) + " threads; at most " +
                              std::to_string(kMaxThreads) + " (set run.threads or OMP_NUM_THREADS lower)");
}

Runner::Runner(const config::Config& cfg, std::ostream& log) : log_(log) {
  check_threads(cfg);
  dir_ = cfg.string("run.output_dir");
  out_dir_ = std::make_unique<io::OutputDir>(dir_);  // removed again if refused before writing
  lock_ = std::make_unique<io::DirLock>(dir_);
  if (const int n = io::remove_stale_temporaries(dir_)) log_ << "removed " << n << " temporaries left by a killed run in " << dir_ << "\n";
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
  if (scene_.cells) {
    monitor_ = std::make_unique<CellMonitor>(scene_);
    membrane_digest_ = scene_.membrane_digest;
  }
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
    solver_->on_reorder = [this](const std::vector<std::uint32_t>&) { scene_.cells->reindex(particles_); };
    const auto& prm = solver_->params();
    if (prm.contact > 0 && prm.contact_surface) {
      contact_ = std::make_unique<MembraneContact>(*scene_.cells, scene_.box, solver_->contact_k(),
                                                   prm.contact_range * prm.dp, prm.skin * prm.h);  // the lists' skin
    }
  }
  const auto& prm = solver_->params();
  if (scene_.query || scene_.channel) {
    // a surface's table at dp / 2 (the capillary: its exact profile, the channel: its plates),
    // exact within the list skin and two cell diagonals of the surface
    const double g = 0.5 * prm.dp, margin = prm.skin * prm.h;
    const auto t0 = std::chrono::steady_clock::now();
    wall_distance_ = std::make_unique<WallDistance>(
        scene_.channel   ? WallDistance::plates(0.5 * scene_.channel->height)
        : scene_.profile ? WallDistance::from_profile(*scene_.profile)
                         : WallDistance::from_surface(*scene_.query, scene_.box, g,
                                                      scene_.wall_penalty_depth + margin + 2 * std::sqrt(3.0) * g));
    if (scene_.wall_penalty > 0) {
      wall_penalty_ = std::make_unique<WallPenalty>(*wall_distance_, scene_.wall_penalty, scene_.wall_penalty_depth, margin);
      log_ << "wall penalty: " << scene_.wall_penalty << " um/us^2 at the depth " << scene_.wall_penalty_depth
           << " um beyond the wall surface; distance "
           << (scene_.channel   ? std::string("to the plates")
               : scene_.profile ? std::string("to the capillary's profile")
                                : "table of " + std::to_string(wall_distance_->nodes()) + " nodes at " + std::to_string(g) + " um")
           << ", " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
    }
  }
  if (contact_ || wall_penalty_) {
    solver_->on_lists = [this] {
      if (contact_) contact_->rebuild(particles_);
      if (wall_penalty_) wall_penalty_->rebuild(particles_);
    };
  }
  if (scene_.cells || wall_penalty_) {
    solver_->external_forces = [this](sph::ParticleSet& p) {
      // every step's external forces anew: the nodes' are set by the membranes, the contact's
      // and the wall penalty's are added to zero
      if (wall_penalty_) {
        std::fill(p.fx.begin(), p.fx.end(), 0.0);
        std::fill(p.fy.begin(), p.fy.end(), 0.0);
        std::fill(p.fz.begin(), p.fz.end(), 0.0);
      }
      if (scene_.cells) scene_.cells->apply_forces(p, scene_.box);  // sets the nodes' forces
      if (contact_) contact_->add_forces(p);
      if (wall_penalty_) wall_penalty_->add_forces(p);
    };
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

std::pair<size_t, double> Runner::wall_crossing() const {
  if (!wall_distance_) return {0, 0.0};
  const auto& p = particles_;
  size_t n = 0;
  double deepest = 0;
  const auto np = static_cast<std::ptrdiff_t>(p.size());
#pragma omp parallel for schedule(static) reduction(+ : n) reduction(max : deepest)
  for (std::ptrdiff_t k = 0; k < np; ++k) {
    const auto i = static_cast<size_t>(k);
    if (p.is_wall(i)) continue;
    const double s = wall_distance_->eval(p.x[i], p.y[i], p.z[i], nullptr);
    if (s < 0) {
      ++n;
      deepest = std::max(deepest, -s);
    }
  }
  return {n, deepest};
}

size_t Runner::escaped_count() const {
  size_t n = 0;
#pragma omp parallel for reduction(+ : n)
  for (size_t i = 0; i < particles_.size(); ++i)
    if (!particles_.is_wall(i) && scene_.escaped(particles_.x[i], particles_.y[i], particles_.z[i])) ++n;
  return n;
}

std::string Runner::instability_report() const {
  size_t worst = particles_.size(), lowest = particles_.size();
  double err = -1;
  for (size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.is_wall(i)) continue;
    const double e = std::abs(particles_.rho[i] / solver_->params().species[particles_.species[i]].rho0 - 1.0);
    if (std::isfinite(e) && e > err) err = e, worst = i;
    if (std::isfinite(particles_.p[i]) && (lowest == particles_.size() || particles_.p[i] < particles_.p[lowest]))
      lowest = i;
  }
  if (worst == particles_.size() || lowest == particles_.size()) return "";
  char b[512];
  const double p_low = particles_.p[lowest] / Pa, p_b = solver_->params().p_background / Pa;
  int n = std::snprintf(b, sizeof b,
                        "; largest density error %.4g at a %s particle at (%.2f, %.2f, %.2f) um; lowest fluid pressure "
                        "%.0f Pa at (%.2f, %.2f, %.2f) um",
                        err, sph::species_name(static_cast<sph::Species>(particles_.species[worst])), particles_.x[worst], particles_.y[worst], particles_.z[worst], p_low,
                        particles_.x[lowest], particles_.y[lowest], particles_.z[lowest]);
  if (p_low < 0 && n > 0 && static_cast<size_t>(n) < sizeof b)
    std::snprintf(b + n, sizeof b - static_cast<size_t>(n),
                  " (negative: SPH's tensile instability can grow there; a background pressure sph.background_pressure "
                  "above %.0f Pa, now %.0f, keeps every pressure positive: README, Equation of state)",
                  p_b - p_low, p_b);
  return b;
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
  series_.viscous_bound.push_back(solver_->viscous_bound());
  const auto [crossed, depth] = wall_crossing();
  series_.wall_crossed.push_back(static_cast<double>(crossed));
  series_.wall_depth.push_back(depth);
  // the step's own viscous number (at most sph.viscous_number; lower where another limit sets
  // the step, as with the viscosity sub-steps) against the bound
  if (series_.viscous_bound.back() < solver_->step_viscous_number() && !viscous_warned_) {
    viscous_warned_ = true;
    std::fprintf(stdout,
                 "warning: the step's viscous number %.4g (sph.viscous_number %.4g) is above the Gershgorin bound %.4g "
                 "of the state at t = %.5f ms: the viscous step is not guaranteed stable (README, Time step)\n",
                 solver_->step_viscous_number(), solver_->params().visc, series_.viscous_bound.back(),
                 solver_->time / ms);
  }
  if (monitor_) monitor_->sample(particles_, *solver_, flow_rate_mean() * ms, wall_distance_.get());
  next_sample_ = next_on_grid(solver_->time, sample_interval());
}

double Runner::sample_interval() const { return flow::sample_interval(scene_.cfg); }

void Runner::remove_frames_after_checkpoint() {
  // the files a stopped run wrote after its checkpoint carry indices from output_index_ (the
  // particles) and from the cells' .pvd length on; the resumed run writes its own in their place
  const long cells_from = monitor_ ? static_cast<long>(monitor_->frames()) : -1;
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    long index = -1, from = -1;
    if (name.size() == 22 && name.rfind("particles_", 0) == 0 && name.compare(16, 4, ".vtu") == 0)
      index = std::strtol(name.c_str() + 10, nullptr, 10), from = output_index_;
    else if (name.size() == 16 && name.rfind("cells_", 0) == 0 && name.compare(12, 4, ".vtp") == 0 && cells_from >= 0)
      index = std::strtol(name.c_str() + 6, nullptr, 10), from = cells_from;
    std::error_code rm;
    if (index >= 0 && index >= from && fs::remove(it->path(), rm)) ++removed;
  }
  if (removed) log_ << "removed " << removed << " frames written after the checkpoint (the stopped run's last output)\n";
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
    f.close();  // checked: a full disk fails here, before the commit
  }
  af.commit();
}

void Runner::write_outputs() {
  const size_t esc = escaped_count();
  if (esc > 0) {
    std::array<size_t, sph::kNumSpecies> by{};
    for (size_t i = 0; i < particles_.size(); ++i)
      if (!particles_.is_wall(i) && scene_.escaped(particles_.x[i], particles_.y[i], particles_.z[i]))
        ++by[particles_.species[i]];
    std::ostringstream s;
    s << "step " << solver_->steps << " (t = " << solver_->time / ms << " ms): " << esc
      << " fluid particles escaped the walls (";
    for (int k = 0; k < 3; ++k) s << (k ? ", " : "") << by[k] << ' ' << sph::species_name(static_cast<sph::Species>(k));
    s << ")";
    message_ = s.str();
  }
  if (monitor_) {
    monitor_->write_tables(dir_, finished_);
    monitor_->write_shapes(dir_, particles_, solver_->time / ms);
  }
  write_series();
  last_output_ = solver_->time;
  next_output_ = next_on_grid(solver_->time, scene_.cfg.real("run.output_interval") * ms);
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
  // A run resumed with a shorter run.output_interval or run.series_interval (--resume --set):
  // the next output and sample on the new grid, not at the stored times of the old one. With
  // the intervals unchanged the new grid gives the stored times again (a plain continuation is
  // unchanged); a fresh run's are 0 (outputs at t = 0).
  next_output_ = std::min(next_output_, next_on_grid(solver_->time, cfg.real("run.output_interval") * ms));
  next_sample_ = std::min(next_sample_, next_on_grid(solver_->time, sample_interval()));
  size_t fluid = 0;
  for (size_t i = 0; i < particles_.size(); ++i) fluid += !particles_.is_wall(i);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last = t0;
  long last_steps = solver_->steps;
  double last_time = solver_->time;
  const long start_steps = solver_->steps, start_rebuilds = solver_->rebuilds;
  const double start_rebuild_s = solver_->rebuild_seconds;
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
        << scene_.max_density_error << " at step " << solver_->steps << " (t = " << solver_->time / ms << " ms)"
        << instability_report();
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
    if (monitor_ && monitor_->stop()) {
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
      // ETA to the end time, or to the stop rule's event where the leading cell's speed tells it
      double to_go = t_end - solver_->time;
      const double to_event = monitor_ ? monitor_->time_to_stop() : -1;
      if (to_event >= 0) to_go = std::min(to_go, to_event);
      const double eta = sim_rate > 0 ? to_go / sim_rate : 0;
      std::string cell;
      if (monitor_ && !monitor_->tracks().empty()) {
        char b[96];
        std::snprintf(b, sizeof b, "  cell 1 at x %.2f um (%s)", monitor_->tracks().front().x,
                      monitor_->outcome(false).c_str());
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
  finished_ = status == RunStatus::finished;
  // The checkpoint first, then the last output: a stop off the output grid (a signal,
  // run.max_steps, run.end_time, a stop rule) shows its final state, but the checkpoint holds
  // only the rows and frames on the grid, so that a resumed run leaves every file as a run never
  // stopped would (the off-grid row and frame are overwritten or removed on resume).
  if (status != RunStatus::unstable) write_checkpoint(ckpath);
  if (status != RunStatus::unstable && last_output_ != solver_->time) {
    if (series_.time.empty() || series_.time.back() != solver_->time / ms) sample();  // once per time
    write_outputs();
    if (!message_.empty() && status == RunStatus::finished) status = RunStatus::unstable;
  } else {
    write_series();  // what was sampled so far stays readable
  }
  if (monitor_) {
    monitor_->write_tables(dir_, finished_);  // with the final outcome
    std::fprintf(stdout, "cells: leading cell %s\n", monitor_->outcome(finished_).c_str());
  }
  if (!series_.viscous_bound.empty())
    std::fprintf(stdout, "viscous step: sph.viscous_number %.4g, Gershgorin bound %.4g (lowest of %zu samples)\n",
                 solver_->params().visc,
                 *std::min_element(series_.viscous_bound.begin(), series_.viscous_bound.end()),
                 series_.viscous_bound.size());
  if (contact_) {
    const auto& cs = contact_->stats();
    std::fprintf(stdout,
                 "membrane contact (surface, r_c %.3g um): %zu candidate pairs, %zu in range at the last step, at most %zu; "
                 "closest approach %s; longest membrane edge %.3f um\n",
                 solver_->params().contact_range * solver_->params().dp, cs.candidates, cs.active, cs.max_active,
                 cs.max_active ? (std::to_string(cs.min_distance) + " um").c_str() : "none", cs.max_edge);
  }
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  if (const long builds = solver_->rebuilds - start_rebuilds; builds > 0)
    std::fprintf(stdout, "neighbour lists: %ld builds (every %.1f steps), %.1f s, %.1f %% of the wall time\n", builds,
                 double(solver_->steps - start_steps) / builds, solver_->rebuild_seconds - start_rebuild_s,
                 100 * (solver_->rebuild_seconds - start_rebuild_s) / wall);
  if (solver_->substep_steps > 0)
    std::fprintf(stdout,
                 "viscosity sub-steps: the excess over %.4g Pa s, %zu pairs in %zu rows at the last list build, %.3g "
                 "sub-steps per step (%ld steps), %.1f s, %.1f %% of the wall time\n",
                 solver_->params().mu_explicit * 1e-3, solver_->excess_pairs(), solver_->excess_rows(),
                 double(solver_->substeps) / double(solver_->substep_steps), solver_->substep_steps,
                 solver_->substep_seconds, 100 * solver_->substep_seconds / wall);
  lock_.reset();  // the run is over: its directory is free for the next (a resume in this process too)
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);  // ru_maxrss in kB on Linux
  std::fprintf(stdout,
               "done: %ld steps, t = %.5f ms, %.2f s wall, %.2f M particle-steps/s (%zu fluid particles), peak memory "
               "%.0f MB\n",
               solver_->steps - start_steps, solver_->time / ms, wall,
               fluid * double(solver_->steps - start_steps) / wall / 1e6, fluid, ru.ru_maxrss / 1024.0);
  return status;
}

}  // namespace rbc::flow
