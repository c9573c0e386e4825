#include "stretching.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rbc/measures.hpp"

namespace rbc::stretch {

Frame disc_frame(const Topology& t, ConstPointsRef rest) {
  const DiscShape d = analyse_disc(t, rest);
  Frame f;
  f.center = d.center;
  f.normal = d.axis.normalized();
  Eigen::Vector3d e = Eigen::Vector3d::UnitX();
  if (std::abs(e.dot(f.normal)) > 0.9) e = Eigen::Vector3d::UnitY();
  f.pull = (e - e.dot(f.normal) * f.normal).normalized();
  f.across = f.normal.cross(f.pull).normalized();
  return f;
}

namespace {

std::vector<int> patch_around(ConstPointsRef x, const Eigen::Vector3d& dir, double radius) {
  Eigen::Index end = 0;
  (dir.transpose() * x).maxCoeff(&end);
  std::vector<int> nodes;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if ((x.col(i) - x.col(end)).norm() <= radius) nodes.push_back(static_cast<int>(i));
  return nodes;
}

}  // namespace

Patches contact_patches(ConstPointsRef rest, const Frame& f, double contact_diameter) {
  if (!(contact_diameter > 0)) throw std::invalid_argument("contact diameter must be > 0");
  Patches p{patch_around(rest, f.pull, contact_diameter / 2), patch_around(rest, -f.pull, contact_diameter / 2)};
  std::vector<int> common;
  std::set_intersection(p.plus.begin(), p.plus.end(), p.minus.begin(), p.minus.end(), std::back_inserter(common));
  if (!common.empty())
    throw std::invalid_argument("key 'load.contact_diameter': the two bead contacts overlap (" +
                                std::to_string(common.size()) + " nodes in both): " + std::to_string(contact_diameter) +
                                " um is too large for this cell");
  return p;
}

BeadLoad::BeadLoad(Patches p, const Eigen::Vector3d& pull, double force)
    : p_(std::move(p)), pull_(pull.normalized()), force_(force) {
  if (p_.plus.empty() || p_.minus.empty()) throw std::invalid_argument("a bead contact holds no node");
}

double BeadLoad::add(ConstPointsRef x, PointsRef f) const {
  const double fp = force_ / static_cast<double>(p_.plus.size());
  const double fm = force_ / static_cast<double>(p_.minus.size());
  double e = 0;
  for (int i : p_.plus) {
    f.col(i) += fp * pull_;
    e -= fp * x.col(i).dot(pull_);
  }
  for (int i : p_.minus) {
    f.col(i) -= fm * pull_;
    e += fm * x.col(i).dot(pull_);
  }
  return e;
}

Points BeadLoad::force_field(int nodes) const {
  const Points x = Points::Zero(3, nodes);  // the load's force does not depend on the positions
  Points f = Points::Zero(3, nodes);
  add(x, f);
  return f;
}

namespace {

double patch_position(ConstPointsRef x, const std::vector<int>& nodes, const Eigen::Vector3d& dir) {
  double s = 0;
  for (int i : nodes) s += x.col(i).dot(dir);
  return s / static_cast<double>(nodes.size());
}

}  // namespace

namespace {

struct Solve {
  Points x;
  int evaluations = 0;
  double residual = 0;
  std::string stop_reason;
};

// Minimises at force F from x, restarting LBFGS (fresh memory) while the largest residual
// force exceeds force_tol and the restarts still reduce it: after a force increase its first
// steps can be tiny and it stops on ftol/xtol, or its line search gives up, with the nodes
// still far from balance. Spends at most `budget` evaluations (decremented).
Solve solve_at(const Membrane& m, const Patches& patches, const Eigen::Vector3d& pull, double F, Points x,
               const shapegen::MinimizerOptions& opt, double force_tol, int& budget, std::ostream* progress) {
  const BeadLoad load(patches, pull, F);
  shapegen::MinimizerOptions o = opt;
  Solve s;
  s.residual = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 20 && budget > 0; ++attempt) {
    o.max_evaluations = budget;
    const auto r = shapegen::minimize_rest_shape(m, x, o, progress, &load);
    budget -= r.evaluations;
    s.evaluations += r.evaluations;
    x = r.x;
    const double previous = s.residual;
    s.residual = r.history.back().max_force;
    s.stop_reason = r.stop_reason;
    if (s.residual <= force_tol || s.residual > 0.5 * previous) break;  // converged, or restarts no longer help
  }
  s.x = std::move(x);
  return s;
}

// The shape at force F from the shape x at force F_prev: where the direct step does not
// converge, the step is split in two (continuation), down to 1/64 of it, all within one
// budget of evaluations.
Solve continue_to(const Membrane& m, const Patches& patches, const Eigen::Vector3d& pull, double F_prev, double F,
                  const Points& x, const shapegen::MinimizerOptions& opt, double force_tol, int depth, int& budget,
                  std::ostream* progress) {
  Solve direct = solve_at(m, patches, pull, F, x, opt, force_tol, budget, progress);
  if (direct.residual <= force_tol || depth >= 6 || budget <= 0) return direct;
  const double mid = 0.5 * (F_prev + F);
  Solve half = continue_to(m, patches, pull, F_prev, mid, x, opt, force_tol, depth + 1, budget, progress);
  if (half.residual > force_tol) {  // the first half failed too: no point in the second
    direct.evaluations += half.evaluations;
    return direct;  // (half is a shape at the wrong force)
  }
  Solve rest = continue_to(m, patches, pull, mid, F, half.x, opt, force_tol, depth + 1, budget, progress);
  rest.evaluations += direct.evaluations + half.evaluations;
  if (rest.residual <= direct.residual) return rest;
  direct.evaluations = rest.evaluations;
  return direct;
}

}  // namespace

StretchResult stretch_series(const Membrane& m, ConstPointsRef rest, const Frame& frame, const Patches& patches,
                             const std::vector<double>& forces, const shapegen::MinimizerOptions& opt,
                             double force_tol, double previous_force, std::ostream* progress) {
  StretchResult out;
  Points x = rest;
  const auto& ref = m.reference();
  double F_prev = previous_force;
  for (double F : forces) {
    int budget = opt.max_evaluations;
    Solve s = continue_to(m, patches, frame.pull, F_prev, F, x, opt, force_tol, 0, budget, progress);
    F_prev = F;
    x = std::move(s.x);
    StretchRow row;
    row.force = F;
    row.axial = extent(x, frame.pull);
    row.transverse = largest_transverse_extent(x, frame.pull);
    row.bead_distance = patch_position(x, patches.plus, frame.pull) - patch_position(x, patches.minus, frame.pull);
    row.area_ratio = surface_area(m.topology(), x) / ref.A0;
    row.volume_ratio = enclosed_volume(m.topology(), x) / ref.V0;
    row.energy = m.energies(x);
    row.evaluations = s.evaluations;
    row.stop_reason = s.stop_reason;
    row.max_residual = s.residual;
    out.rows.push_back(std::move(row));
    out.shapes.push_back(x);
  }
  return out;
}

std::vector<double> force_list(double force_max, int steps) {
  if (steps < 1 || !(force_max >= 0)) throw std::invalid_argument("force list: steps >= 1 and force_max >= 0");
  std::vector<double> f;
  for (int k = 0; k <= steps; ++k) f.push_back(force_max * k / steps);
  return f;
}

double linear_axial_compliance(double mu, double axial, double contact_radius) {
  return std::log(axial / contact_radius) / (2 * M_PI * mu);
}


}  // namespace rbc::stretch
