#pragma once
// Per-cell diagnostics of a flowsolver run: the sampled rows (cells.csv / cells.h5), each
// cell's track along the capillary (crossing times interpolated between samples), the
// blocked / passed decision on the leading cell, the stop rules that depend on cells, and the
// membranes' VTK series. The runner owns one when the scene has cells.
#include <limits>
#include <string>
#include <vector>

#include "rbc/h5.hpp"
#include "rbc/membrane.hpp"
#include "rbc/vtk_writer.hpp"
#include "scene.hpp"
#include "steady_state.hpp"
#include "wall_distance.hpp"

namespace rbc::flow {

struct CellRow {  // per-cell diagnostics at one sample
  double time = 0;  // ms
  int cell = 0;     // 1 = the leading cell
  Eigen::Vector3d centroid{0, 0, 0}, velocity{0, 0, 0};  // enclosed-volume centroid (um); node mean velocity (m/s)
  double front = 0;  // largest x of the nodes, unwrapped along the path (um)
  double DI = 0, area_ratio = 0;
  double volume_rest_ratio = 0;  // V / V_rest (the rest shape's enclosed volume)
  double volume_V0_ratio = 0;    // V / V0 (the volume penalty's reference, 0.6 of the sphere's)
  double content_ratio = 0;      // SPH volume of the contents (cytoplasm + half the membrane) / V_rest
  double dV_continuity = 0, dV_diffusion_own = 0, dV_diffusion_across = 0;  // its rates (um^3/ms)
  double Eb_over_Kb = 0;
  double rear_depth = 0;  // um, rbc::rear_depth along +x: > 0 rear face concave (parachute), < 0 convex (bullet)
  EnergyBreakdown energy;
  long wrong_side = 0;  // fluid particles on the wrong side of this membrane
  // the smallest signed distance of the cell's nodes to the wall surface (um; < 0: a node inside
  // the wall; NaN without walls, or in rows of a checkpoint of a version that did not write it)
  double wall_gap = std::numeric_limits<double>::quiet_NaN();
  // Tank-treading measures (rbc/shape_measures.hpp; x flow, y velocity gradient, z vorticity):
  // the semi-axes a >= b >= c of the enclosed volume's ellipsoid of inertia (um) and a's
  // direction, L/W and the Taylor deformation seen along y, the inclination of the shear-plane
  // long axis to x (degrees), and the tank-treading rate about +z (rad/ms; < 0 in shear flow
  // u = g y). NaN in rows of a checkpoint of a version that did not write them.
  double semi_a = std::numeric_limits<double>::quiet_NaN(), semi_b = semi_a, semi_c = semi_a;
  Eigen::Vector3d long_axis{semi_a, semi_a, semi_a};
  double lw_xz = semi_a, taylor_xz = semi_a, inclination_xy = semi_a, tt_rate = semi_a;
};

struct CellTrack {          // per cell, along its path
  double x = 0;             // centroid x unwrapped across the periodic seam (um)
  double front = 0;         // front (largest node x), unwrapped likewise (um)
  double t_last = -1;       // ms of the last sample (for interpolated crossings)
  double t_narrowest = -1;  // ms when the centroid crossed the narrowest section (interpolated)
  double t_outlet = -1;     // ms when the centroid reached x = L (interpolated)
  double t_blocked = -1;    // ms when the blocked test first held (leading cell only)
};

// The leading cell's unobstructed reference, measured in the same run before the constriction.
struct Reference {
  double t0 = -1, x0 = 0, q0 = 0, n = 0;  // start of the averaging (ms, um), sum of flow rates, samples
  double t1 = -1, x1 = 0;                 // its end: the front reached the constriction (ms, um)
  double speed = 0, flow = 0;             // um/ms and the mean flow rate (um^3/ms) over it
  bool done() const { return t1 >= 0; }
};

// The blocked test on the leading cell (README, Cells), fed one sample at a time. The
// reference speed and flow rate are averaged from `reference_start` until the cell's front
// reaches the constriction; the cell is blocked when, over the last window of `window` cell
// diameters at the reference speed, neither its front nor its centre advanced `advance` cell
// diameters and the window-mean flow rate is below `flow` times the reference.
struct BlockedRule {
  double reference_start = 0.03;  // ms
  double window = 1.0, advance = 0.1, flow = 0.5;
};
class BlockedTest {
 public:
  BlockedTest(BlockedRule rule, double diameter, double x_constriction)
      : rule_(rule), diameter_(diameter), x_constriction_(x_constriction) {}
  // One sample: time (ms), centroid and front along the path (um), mean flow rate (um^3/ms).
  void add(double t, double x, double front, double flow);
  double t_blocked() const { return t_blocked_; }  // ms; -1: not (yet) blocked
  const Reference& reference() const { return ref_; }
  // Checkpoint: the state as one array, and back.
  std::vector<double> state() const;
  void restore(const std::vector<double>& s);

 private:
  BlockedRule rule_;
  double diameter_, x_constriction_;
  Reference ref_;
  double t_blocked_ = -1;
  std::vector<double> t_, front_, x_, flow_;  // the samples since the reference ended
};

class CellMonitor {
 public:
  explicit CellMonitor(const Scene& scene);
  // One sample of every cell at the current state; flow_rate_mean in um^3/ms; wall: the wall's
  // signed distance (null: no walls).
  void sample(const sph::ParticleSet& p, const SphSolver& solver, double flow_rate_mean, const WallDistance* wall);
  // True when run.stop_when (a cells rule) is met.
  bool stop() const;
  // The leading cell's tank-treading verdict over the samples so far (steady_state.hpp, with
  // run.steady_tolerance); rows without the measures (an earlier version's) are left out.
  // Computed again only when a sample has been added (stop() asks at every step).
  SteadyVerdict steady_verdict() const;
  // Estimated simulated time (us) to the stop rule's event, or a negative value where unknown.
  double time_to_stop() const;
  // The leading cell's outcome so far: passed, blocked, or running; at the end of a run that
  // ended otherwise: "past the narrowest point" (run.stop_when = first_cell_at_narrowest met),
  // "in the shear channel (no outlet)", or "not passed by T_max" (the end time came first).
  std::string outcome(bool finished) const;
  // cells.csv, cell_events.csv and cells.h5 (every sample so far, the events, the outcome).
  void write_tables(const std::string& dir, bool finished) const;
  // A run resumed into another output directory: cells.pvd lists the earlier files there.
  void rebase_outputs(const std::string& from, const std::string& to) { pvd_ = vtk::rebased(pvd_, from, to); }
  // One cells_NNNNNN.vtp of the membranes now and its cells.pvd entry.
  void write_shapes(const std::string& dir, const sph::ParticleSet& p, double time_ms);
  // Checkpoint: node ids, tracks, reference, rows and the VTK series so far.
  void save(const h5::Group& g) const;
  void load(const h5::Group& g, const std::string& path);

  const std::vector<CellRow>& rows() const { return rows_; }

 private:
  mutable size_t verdict_rows_ = static_cast<size_t>(-1);  // rows_.size() when verdict_ was made
  mutable SteadyVerdict verdict_;

 public:
  const std::vector<CellTrack>& tracks() const { return tracks_; }
  const Reference& reference() const { return blocked_.reference(); }

  // cells_*.vtp frames written so far (the next one's index)
  size_t frames() const { return pvd_.size(); }

 private:
  long wrong_side_count(const sph::ParticleSet& p, size_t c, const Points& x) const;

  const Scene& scene_;
  std::vector<CellRow> rows_;
  std::vector<CellTrack> tracks_;
  BlockedTest blocked_;  // on the leading cell
  std::vector<vtk::PvdEntry> pvd_;
};

}  // namespace rbc::flow
