#pragma once
// The run loop of flowsolver: steps, progress lines, VTK / time-series outputs, checkpoints
// (at an interval and on SIGINT / SIGTERM), resume, and instability detection. Per-cell
// diagnostics and the cells' stop rules are the CellMonitor's.
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "rbc/io.hpp"
#include "rbc/vtk_writer.hpp"
#include "cell_monitor.hpp"
#include "membrane_contact.hpp"
#include "scene.hpp"
#include "wall_penalty.hpp"

namespace rbc::flow {

struct Series {  // one row per sample
  std::vector<double> time, dt, kinetic_energy, flow_rate_section, flow_rate_mean, max_density_error, max_speed;
  std::vector<double> step;
  std::vector<double> viscous_bound;  // SphSolver::viscous_bound() of the sampled state
  // fluid particles beyond the wall surface (signed distance < 0) and the deepest of them (um)
  std::vector<double> wall_crossed, wall_depth;
  // The one list of columns (name, data, units): output file, checkpoint and resume use it.
  template <class F>
  void for_each_column(F&& f) {
    f("time", time, "ms");
    f("step", step, "1");
    f("dt", dt, "us");
    f("kinetic_energy", kinetic_energy, "J");
    f("flow_rate_section", flow_rate_section, "um^3/ms");
    f("flow_rate_mean", flow_rate_mean, "um^3/ms");
    f("max_density_error", max_density_error, "1");
    f("max_speed", max_speed, "m/s");
    f("viscous_bound", viscous_bound, "1");
    f("wall_crossed", wall_crossed, "1");
    f("wall_depth", wall_depth, "um");
  }
};

// run.threads, and OMP_NUM_THREADS where run.threads = 0, within kMaxThreads; throws
// config::ConfigError otherwise. Runs before any output is made.
void check_threads(const config::Config& cfg);

enum class RunStatus { finished, interrupted, unstable };

class Runner {
 public:
  // Fresh run: seeds particles.
  Runner(const config::Config& cfg, std::ostream& log);
  // Resume from a checkpoint; `overrides` may change run.* keys only.
  static std::unique_ptr<Runner> resume(const std::string& checkpoint, const std::vector<std::string>& overrides,
                                        std::ostream& log);
  // Why `checkpoint` cannot continue the run that `fresh` describes: a different checkpoint
  // schema version, a scene that differs outside the run.* keys (each differing key named), or a
  // membrane file whose content differs from the one the run began with. Empty when it can.
  // Throws io::IoError when the file is not a readable flowsolver checkpoint.
  static std::string continue_mismatch(const std::string& checkpoint, const config::Config& fresh);
  // The solver refers to this object's particles: not copyable, not movable.
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  RunStatus run();
  const std::string& message() const { return message_; }
  sph::ParticleSet& particles() { return particles_; }
  SphSolver& solver() { return *solver_; }
  const Scene& scene() const { return scene_; }
  const Series& series() const { return series_; }
  const std::vector<CellRow>& cell_rows() const { return monitor_->rows(); }
  const std::vector<CellTrack>& cell_tracks() const { return monitor_->tracks(); }
  const CellMonitor* monitor() const { return monitor_.get(); }
  const MembraneContact* contact() const { return contact_.get(); }
  const WallPenalty* wall_penalty() const { return wall_penalty_.get(); }
  void write_checkpoint(const std::string& path);

  // Diagnostics of the current state.
  double kinetic_energy() const;
  double flow_rate_section() const;  // sum of V v_x, hat-weighted (half-width 2 dp) at section_x
  double flow_rate_mean() const;     // sum V v_x / L
  size_t escaped_count() const;
  // Where the largest density error sits and the lowest fluid pressure now, with a hint when a
  // pressure is negative (SPH's tensile instability): appended to the "unstable" message.
  std::string instability_report() const;

 private:
  Runner(std::ostream& log) : log_(log) {}
  void setup_solver(bool resume);
  void sample();
  void write_outputs();
  void write_series();

  std::ostream& log_;
  sph::ParticleSet particles_;
  Scene scene_;
  std::unique_ptr<SphSolver> solver_;
  Series series_;
  std::vector<vtk::PvdEntry> pvd_;
  std::unique_ptr<CellMonitor> monitor_;  // when the scene has cells
  std::unique_ptr<MembraneContact> contact_;  // cells with cells.contact_model = surface
  std::unique_ptr<WallDistance> wall_distance_;  // a scene with walls: the crossing diagnostics
  std::unique_ptr<WallPenalty> wall_penalty_;     // sph.wall_penalty > 0 and a scene with walls
  // fluid particles beyond the wall surface and the deepest (um) of the current state
  std::pair<size_t, double> wall_crossing() const;
  bool finished_ = false;                 // the run loop has ended (for the cells' outcome)
  bool viscous_warned_ = false;           // the viscous number was found above the bound once
  long output_index_ = 0;
  double last_output_ = -1, next_output_ = 0, next_sample_ = 0, next_checkpoint_ = 0;
  double sample_interval() const;  // run.series_interval, or a tenth of run.output_interval (us)
  std::string dir_, message_;
  std::string membrane_digest_;  // membrane_digest() of the cells the run began with (cells only)
  std::unique_ptr<io::OutputDir> out_dir_;  // before lock_: destroyed after it
  std::unique_ptr<io::DirLock> lock_;  // one writer per output directory, from construction to the end of run()
  // A resumed run: the frames (particles_*.vtu, cells_*.vtp) that a stopped run wrote after its
  // checkpoint (its final, off-grid output) are removed, so that the resumed run leaves the files
  // of a run never stopped.
  void remove_frames_after_checkpoint();
};

}  // namespace rbc::flow
