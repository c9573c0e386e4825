#include "rbc/shape_measures.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rbc {

ShapeMeasures shape_measures(const Topology& t, ConstPointsRef x) {
  // Second moments of the enclosed volume, by tetrahedra from the node mean (o): a tetrahedron
  // (0, p, q, r) of signed volume V holds  int y y^T dV = V / 20 (p p^T + q q^T + r r^T + s s^T),
  // s = p + q + r, and int y dV = V s / 4.
  const Eigen::Vector3d o = x.rowwise().mean();
  double V = 0;
  Eigen::Vector3d m1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
  for (const auto& tri : t.triangles) {
    const Eigen::Vector3d p = x.col(tri[0]) - o, q = x.col(tri[1]) - o, r = x.col(tri[2]) - o;
    const double v = p.dot(q.cross(r)) / 6.0;
    const Eigen::Vector3d s = p + q + r;
    V += v;
    m1 += v * s / 4.0;
    m2 += v / 20.0 * (p * p.transpose() + q * q.transpose() + r * r.transpose() + s * s.transpose());
  }
  if (!(V > 0)) throw std::invalid_argument("shape_measures: the surface encloses no positive volume");
  const Eigen::Vector3d c = m1 / V;
  const Eigen::Matrix3d S = m2 / V - c * c.transpose();  // central second moments per unit volume
  ShapeMeasures out;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  for (int k = 0; k < 3; ++k) {  // eigenvalues ascending: a from the largest
    out.semi_axes(k) = std::sqrt(5.0 * std::max(0.0, es.eigenvalues()(2 - k)));
    out.axes.col(k) = es.eigenvectors().col(2 - k);
  }
  // the x-z block's eigenvalues (a 2 x 2 symmetric matrix)
  const double xx = S(0, 0), zz = S(2, 2), xz = S(0, 2);
  const double mean = 0.5 * (xx + zz), half = std::hypot(0.5 * (xx - zz), xz);
  const double L = std::sqrt(std::max(0.0, mean + half)), W = std::sqrt(std::max(0.0, mean - half));
  out.lw_xz = W > 0 ? L / W : std::numeric_limits<double>::infinity();
  out.taylor_xz = L + W > 0 ? (L - W) / (L + W) : 0.0;
  {
    const double m = 0.5 * (S(0, 0) + S(1, 1)), h = std::hypot(0.5 * (S(0, 0) - S(1, 1)), S(0, 1));
    out.l_xy = std::sqrt(5.0 * std::max(0.0, m + h));
    out.w_xy = std::sqrt(5.0 * std::max(0.0, m - h));
  }
  double theta = 0.5 * std::atan2(2.0 * S(0, 1), S(0, 0) - S(1, 1));  // in (-pi/2, pi/2]
  out.inclination_xy_deg = theta * 180.0 / std::numbers::pi;
  return out;
}

double rotation_rate(ConstPointsRef x, ConstPointsRef v, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d n = axis.normalized();
  const Eigen::Vector3d xm = x.rowwise().mean(), vm = v.rowwise().mean();
  double num = 0, den = 0;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d r = x.col(i) - xm, u = v.col(i) - vm;
    const Eigen::Vector3d rp = r - r.dot(n) * n;
    num += r.cross(u).dot(n);
    den += rp.squaredNorm();
  }
  return den > 0 ? num / den : 0.0;
}

double tank_treading_rate(ConstPointsRef x, ConstPointsRef v, const ShapeMeasures& s) {
  const double L = s.l_xy, W = s.w_xy;
  const double k = L > 0 && W > 0 ? (L * L + W * W) / (2 * L * W) : 1.0;
  return k * rotation_rate(x, v, Eigen::Vector3d::UnitZ());
}

}  // namespace rbc
