#include "cell_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "rbc/io.hpp"
#include "rbc/measures.hpp"
#include "rbc/membrane_terms.hpp"
#include "rbc/shape_measures.hpp"
#include "rbc/units.hpp"
#include "rbc/version.hpp"

namespace rbc::flow {
namespace fs = std::filesystem;
using namespace units;

namespace {

// The one list of per-cell diagnostic columns: CSV, cells.h5 and the checkpoint all use it.
// Values are in output units (energies in J); energy terms follow the fixed columns.
struct CellColumn {
  std::string name, csv, unit;
  double (*get)(const CellRow&);
  void (*set)(CellRow&, double);
};

#define RBC_COLUMN(name, csv, unit, expr)                                                         \
  CellColumn {                                                                                    \
    name, csv, unit, [](const CellRow& r) { return double(r.expr); }, [](CellRow& r, double v) { \
      r.expr = static_cast<decltype(r.expr)>(v);                                                  \
    }                                                                                             \
  }

const std::vector<CellColumn>& cell_columns() {
  static const std::vector<CellColumn> c = {
      RBC_COLUMN("time", "time_ms", "ms", time),
      RBC_COLUMN("cell", "cell", "1", cell),
      RBC_COLUMN("centroid_x", "x_um", "um (enclosed-volume centroid)", centroid(0)),
      RBC_COLUMN("centroid_y", "y_um", "um (enclosed-volume centroid)", centroid(1)),
      RBC_COLUMN("centroid_z", "z_um", "um (enclosed-volume centroid)", centroid(2)),
      RBC_COLUMN("front_x", "front_x_um", "um (largest node x, along the path)", front),
      RBC_COLUMN("velocity_x", "vx_m_per_s", "m/s", velocity(0)),
      RBC_COLUMN("velocity_y", "vy_m_per_s", "m/s", velocity(1)),
      RBC_COLUMN("velocity_z", "vz_m_per_s", "m/s", velocity(2)),
      RBC_COLUMN("DI", "DI", "1", DI),
      RBC_COLUMN("area_ratio", "A_over_A0", "1", area_ratio),
      RBC_COLUMN("V_over_Vrest", "V_over_Vrest", "1 (rest shape's enclosed volume)", volume_rest_ratio),
      RBC_COLUMN("V_over_V0", "V_over_V0", "1 (volume penalty's reference V0)", volume_V0_ratio),
      RBC_COLUMN("Vsph_over_Vrest", "Vsph_over_Vrest", "1 (sum m/rho of cytoplasm + half the membrane)", content_ratio),
      RBC_COLUMN("dVsph_continuity", "dVsph_continuity_um3_per_ms", "um^3/ms", dV_continuity),
      RBC_COLUMN("dVsph_diffusion_own", "dVsph_diffusion_own_um3_per_ms", "um^3/ms", dV_diffusion_own),
      RBC_COLUMN("dVsph_diffusion_across", "dVsph_diffusion_across_um3_per_ms", "um^3/ms", dV_diffusion_across),
      RBC_COLUMN("Eb_over_Kb", "Eb_over_Kb_um", "um", Eb_over_Kb),
      RBC_COLUMN("rear_depth", "rear_depth_um", "um (> 0: rear face concave at the axis, a parachute; < 0: convex)",
                 rear_depth),
      CellColumn{"energy_total", "E_total_J", "J", [](const CellRow& r) { return r.energy.total / units::J; },
                 [](CellRow& r, double v) { r.energy.total = v * units::J; }},
      RBC_COLUMN("wrong_side", "wrong_side", "1", wrong_side),
      RBC_COLUMN("wall_gap", "wall_gap_um", "um (smallest distance of a node to the wall surface; < 0: inside it)",
                 wall_gap),
      RBC_COLUMN("semi_axis_a", "a_um", "um (ellipsoid of inertia of the enclosed volume, largest)", semi_a),
      RBC_COLUMN("semi_axis_b", "b_um", "um (ellipsoid of inertia, middle)", semi_b),
      RBC_COLUMN("semi_axis_c", "c_um", "um (ellipsoid of inertia, smallest)", semi_c),
      RBC_COLUMN("long_axis_x", "long_axis_x", "1 (direction of a)", long_axis(0)),
      RBC_COLUMN("long_axis_y", "long_axis_y", "1 (direction of a)", long_axis(1)),
      RBC_COLUMN("long_axis_z", "long_axis_z", "1 (direction of a)", long_axis(2)),
      RBC_COLUMN("L_over_W_xz", "L_over_W_xz", "1 (seen along y: the flow-vorticity plane)", lw_xz),
      RBC_COLUMN("taylor_xz", "taylor_xz", "1 ((L - W) / (L + W) seen along y)", taylor_xz),
      RBC_COLUMN("inclination_xy", "inclination_xy_deg", "degrees (shear-plane long axis to x, > 0 towards +y)",
                 inclination_xy),
      RBC_COLUMN("tt_rate", "tt_rate_rad_per_ms", "rad/ms (tank-treading rate about +z; < 0 in u = g y)", tt_rate),
  };
  return c;
}
#undef RBC_COLUMN

std::string column_names() {
  std::string s;
  for (const auto& c : cell_columns()) s += (s.empty() ? "" : ",") + c.name;
  return s;
}

// The time at which a path x(t), linear between (t0, x0) and (t1, x1), reaches X.
double crossing(double t0, double x0, double t1, double x1, double X) {
  return x1 > x0 ? t0 + (X - x0) / (x1 - x0) * (t1 - t0) : t1;
}

constexpr int kTrackWidth = 6;  // values per track in the checkpoint

}  // namespace

namespace {

double largest_extent(const Points& x) {
  double d = 0;
  for (int a = 0; a < 3; ++a) d = std::max(d, x.row(a).maxCoeff() - x.row(a).minCoeff());
  return d;
}

BlockedRule blocked_rule(const config::Config& cfg) {
  return {cfg.real("cells.reference_start"), cfg.real("cells.blocked_window"), cfg.real("cells.blocked_advance"),
          cfg.real("cells.blocked_flow")};
}

// where the wall starts to narrow: the capillary's first transition, else the section
double constriction_start(const Scene& sc) {
  return sc.profile ? sc.profile->narrow_start() - sc.profile->transition_in_length() : sc.section_x;
}

}  // namespace

void BlockedTest::add(double t, double x, double front, double flow) {
  if (!ref_.done()) {
    if (ref_.t0 < 0 && t >= rule_.reference_start) {
      ref_.t0 = t;
      ref_.x0 = x;
    }
    if (ref_.t0 < 0) return;
    ref_.q0 += flow;
    ref_.n += 1;
    if (front >= x_constriction_ && t > ref_.t0) {
      ref_.t1 = t;
      ref_.x1 = x;
      ref_.speed = (ref_.x1 - ref_.x0) / (ref_.t1 - ref_.t0);
      ref_.flow = ref_.q0 / ref_.n;
    }
    if (!ref_.done()) return;
  }
  t_.push_back(t);
  front_.push_back(front);
  x_.push_back(x);
  flow_.push_back(flow);
  if (t_blocked_ >= 0 || !(ref_.speed > 0)) return;
  const double window = rule_.window * diameter_ / ref_.speed;  // ms
  const double t_start = t - window;
  if (t_start < ref_.t1) return;
  // the front at the window's start, and the mean flow rate over the window
  size_t k0 = 0;
  while (k0 + 1 < t_.size() && t_[k0 + 1] <= t_start) ++k0;
  double qsum = 0, qn = 0;
  for (size_t k = k0; k < t_.size(); ++k) {
    qsum += flow_[k];
    qn += 1;
  }
  // neither its front nor its centre advanced (a cell that pushes a tongue into a narrow neck
  // stalls at the front while its body still flows in)
  const bool stalled = std::max(front - front_[k0], x - x_[k0]) < rule_.advance * diameter_;
  const bool low_flow = qsum / qn < rule_.flow * ref_.flow;
  if (stalled && low_flow) t_blocked_ = t;
}

std::vector<double> BlockedTest::state() const {
  std::vector<double> s = {ref_.t0, ref_.x0, ref_.q0, ref_.n, ref_.t1, ref_.x1, ref_.speed, ref_.flow, t_blocked_};
  for (size_t k = 0; k < t_.size(); ++k) s.insert(s.end(), {t_[k], front_[k], x_[k], flow_[k]});
  return s;
}

void BlockedTest::restore(const std::vector<double>& s) {
  if (s.size() < 9 || (s.size() - 9) % 4 != 0) throw std::invalid_argument("blocked-test state of the wrong length");
  ref_ = {s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]};
  t_blocked_ = s[8];
  t_.clear();
  front_.clear();
  x_.clear();
  flow_.clear();
  for (size_t k = 9; k < s.size(); k += 4) {
    t_.push_back(s[k]);
    front_.push_back(s[k + 1]);
    x_.push_back(s[k + 2]);
    flow_.push_back(s[k + 3]);
  }
}

CellMonitor::CellMonitor(const Scene& scene)
    : scene_(scene),
      blocked_(blocked_rule(scene.cfg), largest_extent(scene.cells->file().rest), constriction_start(scene)) {}

long CellMonitor::wrong_side_count(const sph::ParticleSet& p, size_t c, const Points& x) const {
  const auto& cells = *scene_.cells;
  WallSurface ws{x, cells.file().topo.triangles, std::vector<std::uint8_t>(cells.file().topo.triangles.size(), 0)};
  const SurfaceQuery q(ws);
  const Eigen::Vector3d lo = x.rowwise().minCoeff(), hi = x.rowwise().maxCoeff(), mid = 0.5 * (lo + hi);
  long n = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto s = static_cast<sph::Species>(p.species[i]);
    const bool own_cyt = s == sph::Species::cytoplasm && p.cell[i] == static_cast<std::int32_t>(c);
    // plasma and the other cells' cytoplasm belong outside, this cell's cytoplasm inside
    if (s != sph::Species::plasma && s != sph::Species::cytoplasm) continue;
    // unwrap next to the middle of the cell's box (exact for a cell shorter than the period)
    const double px = mid(0) + scene_.box.wrap_delta(0, p.x[i] - mid(0));
    const double py = mid(1) + scene_.box.wrap_delta(1, p.y[i] - mid(1));
    const double pz = mid(2) + scene_.box.wrap_delta(2, p.z[i] - mid(2));
    const bool in_box = px >= lo(0) && px <= hi(0) && py >= lo(1) && py <= hi(1) && pz >= lo(2) && pz <= hi(2);
    if (own_cyt) n += !in_box || !q.inside(px, py, pz);
    else if (in_box) n += q.inside(px, py, pz);
  }
  return n;
}

void CellMonitor::sample(const sph::ParticleSet& p, const SphSolver& solver, double flow_rate_mean,
                         const WallDistance* wall) {
  const auto& cells = *scene_.cells;
  const auto& topo = cells.file().topo;
  const double t = solver.time / ms;
  const auto rates = solver.cell_volume_rates(cells.count());
  const std::vector<double> content = cells.content_volumes(p);
  const bool first = tracks_.empty();
  if (first) tracks_.assign(cells.count(), {});
  for (size_t c = 0; c < cells.count(); ++c) {
    const Points x = cells.positions(p, scene_.box, c);
    Points vel(3, x.cols());
    cells.velocities(p, c, vel);
    const Eigen::Vector3d v = vel.rowwise().mean();
    const double DI = scene_.channel ? deformation_index(x, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY())
                                     : capillary_deformation_index(x, Eigen::Vector3d::UnitX());
    const Eigen::Vector3d cen = volume_centroid(topo, x);
    const double front = x.row(0).maxCoeff();
    auto& tr = tracks_[c];
    if (first) {
      tr.x = cen(0);
      tr.front = front;
    }
    // path tracking (unwrapped across the periodic seam), crossings interpolated between samples
    const double x_new = tr.x + scene_.box.wrap_delta(0, cen(0) - tr.x);
    const double f_new = tr.front + scene_.box.wrap_delta(0, front - tr.front);
    if (tr.t_last >= 0) {
      if (tr.t_narrowest < 0 && tr.x < scene_.section_x && x_new >= scene_.section_x)
        tr.t_narrowest = crossing(tr.t_last, tr.x, t, x_new, scene_.section_x);
      if (tr.t_outlet < 0 && tr.x < scene_.flow_length && x_new >= scene_.flow_length)
        tr.t_outlet = crossing(tr.t_last, tr.x, t, x_new, scene_.flow_length);
    }
    tr.x = x_new;
    tr.front = f_new;
    tr.t_last = t;
    const double V = enclosed_volume(topo, x);
    CellRow row;
    row.time = t;
    row.cell = static_cast<int>(c) + 1;
    row.centroid = cen;
    row.velocity = v;
    row.front = f_new;
    row.DI = DI;
    row.area_ratio = surface_area(topo, x) / cells.file().ref.A0;
    row.volume_rest_ratio = V / cells.rest_volume();
    row.volume_V0_ratio = V / cells.file().ref.V0;
    row.content_ratio = content[c] / cells.rest_volume();
    row.dV_continuity = rates[c].continuity * ms;
    row.dV_diffusion_own = rates[c].diffusion_own * ms;
    row.dV_diffusion_across = rates[c].diffusion_across * ms;
    row.Eb_over_Kb = normalized_bending_energy(topo, x, cells.file().ref.rest_angle);
    row.rear_depth = rear_depth(topo, x, Eigen::Vector3d::UnitX());
    row.energy = cells.membrane(c).energies(x);
    row.wrong_side = wrong_side_count(p, c, x);
    const ShapeMeasures shape = shape_measures(topo, x);
    row.semi_a = shape.semi_axes(0);
    row.semi_b = shape.semi_axes(1);
    row.semi_c = shape.semi_axes(2);
    // the long axis's sign made definite: pointing to +x (else +y, else +z)
    Eigen::Vector3d la = shape.axes.col(0);
    const int lead = std::abs(la(0)) > 1e-9 ? 0 : (std::abs(la(1)) > 1e-9 ? 1 : 2);
    if (la(lead) < 0) la = -la;
    row.long_axis = la;
    row.lw_xz = shape.lw_xz;
    row.taylor_xz = shape.taylor_xz;
    row.inclination_xy = shape.inclination_xy_deg;
    row.tt_rate = tank_treading_rate(x, vel, shape) * ms;  // rad/us -> rad/ms
    if (wall) {
      double gap = std::numeric_limits<double>::infinity();
      for (long n = 0; n < x.cols(); ++n)
        gap = std::min(gap, wall->eval(scene_.box.wrap_position(0, x(0, n)), scene_.box.wrap_position(1, x(1, n)),
                                       scene_.box.wrap_position(2, x(2, n)), nullptr));
      row.wall_gap = gap;
    }
    rows_.push_back(std::move(row));
  }
  // the blocked test on the leading cell (capillaries and surfaces, not the shear channel)
  if (!scene_.channel) {
    blocked_.add(t, tracks_.front().x, tracks_.front().front, flow_rate_mean);
    tracks_.front().t_blocked = blocked_.t_blocked();
  }
}

bool CellMonitor::stop() const {
  const std::string& w = scene_.cfg.string("run.stop_when");
  if (w == "end_time" || tracks_.empty()) return false;
  const auto& lead = tracks_.front();
  if (w == "first_cell_at_narrowest")
    return lead.t_narrowest >= 0 && lead.x >= scene_.section_x + scene_.cfg.real("run.stop_past_narrowest");
  if (w == "first_cell_at_outlet") return lead.t_outlet >= 0;
  if (w == "first_cell_blocked_or_at_outlet") return lead.t_outlet >= 0 || lead.t_blocked >= 0;
  if (w == "tank_treading_steady") return steady_verdict().steady;
  for (const auto& t : tracks_)  // cells_done
    if (t.t_outlet < 0) return lead.t_blocked >= 0;
  return true;
}

SteadyVerdict CellMonitor::steady_verdict() const {
  if (verdict_rows_ == rows_.size()) return verdict_;
  verdict_rows_ = rows_.size();
  std::vector<SteadySample> s;
  for (const auto& r : rows_)
    if (r.cell == 1 && std::isfinite(r.tt_rate) && std::isfinite(r.lw_xz) && std::isfinite(r.inclination_xy))
      s.push_back({r.time, r.tt_rate, r.lw_xz, r.inclination_xy});
  verdict_ = tank_treading_steady(s, scene_.cfg.real("run.steady_tolerance"));
  return verdict_;
}

double CellMonitor::time_to_stop() const {
  const std::string& w = scene_.cfg.string("run.stop_when");
  if (tracks_.empty() || rows_.size() < 2 * tracks_.size()) return -1;
  // the leading cell's speed over the last two samples (um/ms)
  const size_t nc = tracks_.size();
  const CellRow& a = rows_[rows_.size() - 2 * nc];
  const CellRow& b = rows_[rows_.size() - nc];
  const double speed = b.time > a.time ? (b.front - a.front) / (b.time - a.time) : 0;
  double target;
  if (w == "first_cell_at_narrowest") target = scene_.section_x + scene_.cfg.real("run.stop_past_narrowest");
  else if (w == "first_cell_at_outlet" || w == "first_cell_blocked_or_at_outlet") target = scene_.flow_length;
  else return -1;
  if (!(speed > 0)) return -1;
  return std::max(0.0, target - tracks_.front().x) / speed * ms;
}

std::string CellMonitor::outcome(bool finished) const {
  if (tracks_.empty()) return "running";
  const auto& lead = tracks_.front();
  if (lead.t_outlet >= 0) return "passed";
  if (lead.t_blocked >= 0) return "blocked";
  if (!finished) return "running";
  // the run ended with the cell neither out nor blocked: by a stop rule short of the outlet,
  // in a channel that has no outlet, or at the end time
  if (scene_.channel)
    return stop() && scene_.cfg.string("run.stop_when") == "tank_treading_steady" ? "tank-treading, steady"
                                                                                   : "in the shear channel (no outlet)";
  if (stop() && scene_.cfg.string("run.stop_when") == "first_cell_at_narrowest") return "past the narrowest point";
  return "not passed by T_max";
}

void CellMonitor::write_tables(const std::string& dir, bool finished) const {
  const auto& cells = *scene_.cells;
  const auto& cols = cell_columns();
  const std::vector<std::string> terms = rows_.empty() ? std::vector<std::string>{} : rows_.front().energy.names;
  // CSV of every sample so far
  {
    std::ostringstream s;
    s.precision(10);
    s << "# flowsolver per-cell diagnostics; " << version_string() << "\n";
    s << "# cell 1 is the one nearest the constriction; energies in J; centroid: enclosed-volume centroid; "
         "V_rest = "
      << cells.rest_volume() << " um^3 (rest shape), V0 = " << cells.file().ref.V0 << " um^3 (volume penalty)\n";
    if (scene_.channel)
      s << "# shear channel: shear rate " << scene_.shear_rate() * 1e6 << " 1/s, shear stress "
        << scene_.shear_rate() * scene_.sph.species[0].mu / Pa << " Pa; DI = extent along x / extent along y\n";
    for (size_t k = 0; k < cols.size(); ++k) s << (k ? "," : "") << cols[k].csv;
    for (const auto& n : terms) s << ",E_" << n << "_J";
    s << '\n';
    for (const auto& r : rows_) {
      for (size_t k = 0; k < cols.size(); ++k) s << (k ? "," : "") << cols[k].get(r);
      for (double e : r.energy.values) s << ',' << e / J;
      s << '\n';
    }
    io::write_text_file((fs::path(dir) / "cells.csv").string(), s.str());
  }
  const std::string result = outcome(finished);
  const SteadyVerdict tt = steady_verdict();
  {
    std::ostringstream e;
    e.precision(10);
    e << "# flowsolver cell events (ms; -1: not yet); " << version_string() << "\n";
    e << "# narrowest section at x = " << scene_.section_x << " um, outlet at x = " << scene_.flow_length
      << " um (along the path), crossings interpolated between samples; leading cell: " << result
      << "; reference speed " << reference().speed / 1e3 << " m/s, flow rate " << reference().flow << " um^3/ms\n";
  if (scene_.channel) {
    e << "# tank-treading (cell 1, run.steady_tolerance " << scene_.cfg.real("run.steady_tolerance")
      << "): " << (tt.steady ? "steady" : "not steady: " + tt.reason) << "; period " << tt.period << " ms, "
      << tt.periods << " periods sampled; over the last two: rate " << tt.rate << " rad/ms (spread " << tt.rate_spread
      << "), L/W " << tt.lw << " (spread " << tt.lw_spread << "), inclination " << tt.inclination << " deg (spread "
      << tt.inclination_spread << ")\n";
  }
    e << "cell,x_path_um,t_narrowest_ms,t_outlet_ms,t_blocked_ms\n";
    for (size_t c = 0; c < tracks_.size(); ++c)
      e << c + 1 << ',' << tracks_[c].x << ',' << tracks_[c].t_narrowest << ',' << tracks_[c].t_outlet << ','
        << tracks_[c].t_blocked << '\n';
    io::write_text_file((fs::path(dir) / "cell_events.csv").string(), e.str());
  }
  {
    io::AtomicFile af(fs::path(dir) / "cells.h5");
    {
      auto f = h5::File::create(af.tmp_path());
      f.attr("program", std::string("flowsolver"));
      f.attr("version", version_string());
      f.attr("scene", scene_.cfg.to_toml());
      f.attr("V_rest_um3", cells.rest_volume());
      f.attr("V0_um3", cells.file().ref.V0);
      f.attr("A0_um2", cells.file().ref.A0);
      if (scene_.channel) {  // S1: strain = shear rate x time
        f.attr("shear_rate_per_s", scene_.shear_rate() * 1e6);
        f.attr("shear_stress_Pa", scene_.shear_rate() * scene_.sph.species[0].mu / Pa);
      }
      auto g = f.create_group("cells");
      for (const auto& col : cols) {
        std::vector<double> v;
        for (const auto& r : rows_) v.push_back(col.get(r));
        g.write(col.name, v, 0, col.unit);
      }
      for (size_t k = 0; k < terms.size(); ++k) {
        std::vector<double> v;
        for (const auto& r : rows_) v.push_back(r.energy.values[k] / J);
        g.write("energy_" + terms[k], v, 0, "J");
      }
      std::vector<double> tn, to, tb, xp;
      for (const auto& tr : tracks_) {
        tn.push_back(tr.t_narrowest);
        to.push_back(tr.t_outlet);
        tb.push_back(tr.t_blocked);
        xp.push_back(tr.x);
      }
      auto ev = f.create_group("events");
      ev.write("t_narrowest", tn, 0, "ms (-1: not yet)");
      ev.write("t_outlet", to, 0, "ms (-1: not yet)");
      ev.write("t_blocked", tb, 0, "ms (-1: not blocked)");
      ev.write("x_path", xp, 0, "um");
      ev.attr("outcome", result);
      ev.attr("reference_speed_m_per_s", reference().speed / 1e3);
      ev.attr("reference_flow_rate_um3_per_ms", reference().flow);
      ev.attr("reference_end_ms", reference().t1);
      // the geometric limit: the narrowest cylinder that holds the rest shape's area and volume
      ev.attr("passage_limit_diameter_um", passage_limit_diameter(cells.file().ref.A0, cells.rest_volume()));
      ev.attr("tank_treading_steady", tt.steady ? 1.0 : 0.0);
      ev.attr("tank_treading_tumbling", tt.tumbling ? 1.0 : 0.0);
      ev.attr("tank_treading_verdict", tt.steady ? std::string("steady") : tt.reason);
      ev.attr("tank_treading_period_ms", tt.period);
      ev.attr("tank_treading_periods", tt.periods);
      ev.attr("tank_treading_rate_rad_per_ms", tt.rate);
      ev.attr("L_over_W_xz_mean", tt.lw);
      ev.attr("inclination_xy_deg_mean", tt.inclination);
      f.close();  // checked: a full disk fails here, before the commit
    }
    af.commit();
  }
}

// The membranes of all cells in one surface file.
void CellMonitor::write_shapes(const std::string& dir, const sph::ParticleSet& p, double time_ms) {
  const auto& cells = *scene_.cells;
  const auto& topo = cells.file().topo;
  const long N = topo.num_nodes;
  const long nc = static_cast<long>(cells.count());
  Points x(3, N * nc);
  std::vector<Triangle> tris;
  std::vector<double> cid(N * nc), vel(3 * N * nc), frc(3 * N * nc), dens(N * nc);
  for (long c = 0; c < nc; ++c) {
    const Points xc = cells.positions(p, scene_.box, static_cast<size_t>(c));
    Points vc(3, N), fc(3, N);
    cells.velocities(p, static_cast<size_t>(c), vc);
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
    for (auto t : topo.triangles)
      tris.push_back({t[0] + static_cast<int>(c * N), t[1] + static_cast<int>(c * N), t[2] + static_cast<int>(c * N)});
  }
  const Topology all = Topology::from_triangles(static_cast<int>(N * nc), tris);
  char name[64];
  std::snprintf(name, sizeof name, "cells_%06zu.vtp", pvd_.size());
  vtk::write_surface((fs::path(dir) / name).string(), all, x,
                     {{"cell_id", 1, cid}, {"velocity_m_per_s", 3, vel}, {"force_N", 3, frc}, {"energy_density_J_per_m2", 1, dens}},
                     {}, {version_string(), scene_.cfg.to_toml(), time_ms});
  pvd_.push_back({time_ms, name});
  vtk::write_pvd((fs::path(dir) / "cells.pvd").string(), pvd_);
}

void CellMonitor::save(const h5::Group& c) const {
  const auto& cells = *scene_.cells;
  std::vector<std::int64_t> ids;
  for (size_t k = 0; k < cells.count(); ++k) ids.insert(ids.end(), cells.node_ids(k).begin(), cells.node_ids(k).end());
  c.write("node_ids", ids, static_cast<size_t>(cells.nodes_per_cell()), "1");
  std::vector<double> tr;
  for (const auto& t : tracks_) tr.insert(tr.end(), {t.x, t.front, t.t_last, t.t_narrowest, t.t_outlet, t.t_blocked});
  c.write("tracks", tr, kTrackWidth, "um, um, ms, ms, ms, ms");
  c.write("blocked_test", blocked_.state(), 0, "reference (ms, um, um^3/ms, 1, ms, um, um/ms, um^3/ms), t_blocked ms, "
          "then (t ms, front um, centroid um, flow rate um^3/ms) per sample");
  // diagnostics so far: the cell columns, then the energy terms (J)
  const auto& cols = cell_columns();
  std::vector<double> rows;
  std::string names;
  for (const auto& r : rows_) {
    for (const auto& col : cols) rows.push_back(col.get(r));
    for (double e : r.energy.values) rows.push_back(e / J);
  }
  if (!rows_.empty())
    for (const auto& n : rows_.front().energy.names) names += (names.empty() ? "" : ",") + n;
  c.write("rows", rows, rows_.empty() ? 0 : cols.size() + rows_.front().energy.values.size(), "cells.h5 units");
  c.attr("energy_names", names);
  c.attr("columns", column_names());
  c.attr("pvd", vtk::pvd_to_string(pvd_));
}

void CellMonitor::load(const h5::Group& cg, const std::string& path) {
  auto& cells = *scene_.cells;
  std::vector<size_t> dims;
  const auto ids = cg.read_int("node_ids", &dims);
  const size_t per = static_cast<size_t>(cells.nodes_per_cell());
  if (dims.size() != 2 || dims[1] != per || dims[0] != cells.count())
    throw io::IoError(path + ": /cells/node_ids does not match the scene's cells");
  std::vector<std::vector<std::int64_t>> v(dims[0]);
  for (size_t c = 0; c < dims[0]; ++c) v[c].assign(ids.begin() + c * per, ids.begin() + (c + 1) * per);
  cells.set_node_ids(std::move(v));
  const auto tr = cg.read_double("tracks");
  if (tr.size() != kTrackWidth * cells.count()) throw io::IoError(path + ": /cells/tracks does not match the scene's cells");
  tracks_.clear();
  for (size_t k = 0; k + kTrackWidth <= tr.size(); k += kTrackWidth)
    tracks_.push_back({tr[k], tr[k + 1], tr[k + 2], tr[k + 3], tr[k + 4], tr[k + 5]});
  try {
    blocked_.restore(cg.read_double("blocked_test"));
  } catch (const std::invalid_argument& e) {
    throw io::IoError(path + ": /cells/blocked_test: " + e.what());
  }
  std::vector<std::string> names;
  {
    std::istringstream ns(cg.attr_string("energy_names"));
    std::string n;
    while (std::getline(ns, n, ',')) names.push_back(n);
  }
  // The stored rows' columns, by name: a checkpoint of an earlier version may lack columns added
  // since (their values in the earlier rows keep CellRow's defaults: NaN for wall_gap); a column
  // this version does not know cannot be continued.
  const std::string have = cg.attr_string("columns");
  const auto& cols = cell_columns();
  std::vector<const CellColumn*> stored;
  {
    std::istringstream hs(have);
    std::string n;
    while (std::getline(hs, n, ',')) {
      const auto it = std::find_if(cols.begin(), cols.end(), [&](const CellColumn& c) { return c.name == n; });
      if (it == cols.end())
        throw io::IoError(path + ": /cells/rows holds the columns \"" + have + "\", this version writes \"" +
                          column_names() + "\" and does not know \"" + n +
                          "\" (a checkpoint of another version; start the run again)");
      stored.push_back(&*it);
    }
  }
  std::vector<size_t> rdims;
  const auto rows = cg.read_double("rows", &rdims);
  const size_t w = stored.size() + names.size();
  if (!rows.empty() && (rdims.size() != 2 || rdims[1] != w))
    throw io::IoError(path + ": /cells/rows is not " + std::to_string(w) + " values wide (" +
                      std::to_string(stored.size()) + " columns and " + std::to_string(names.size()) + " energy terms)");
  rows_.clear();
  verdict_rows_ = static_cast<size_t>(-1);  // the cached verdict was of other rows
  for (size_t k = 0; !names.empty() && k + w <= rows.size(); k += w) {
    CellRow row{};
    for (size_t i = 0; i < stored.size(); ++i) stored[i]->set(row, rows[k + i]);
    row.energy.names = names;
    for (size_t i = 0; i < names.size(); ++i) row.energy.values.push_back(rows[k + stored.size() + i] * J);
    rows_.push_back(row);
  }
  pvd_ = vtk::pvd_from_string(cg.attr_string("pvd"));
}

}  // namespace rbc::flow
