// The tank-treading measures (rbc/shape_measures.hpp) on synthetic shapes with exact answers:
// an ellipsoid's semi-axes, its projections and its inclination; the rotation rate of a rigid
// motion; and the rate of a synthetic tank-treading membrane (material moving along a fixed
// ellipsoid) against its own period.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rbc/mesh.hpp"
#include "rbc/shape_measures.hpp"

using namespace rbc;

namespace {

// The unit sphere mesh mapped onto the ellipsoid of semi-axes (a, b, c), turned by `theta` about z.
Points ellipsoid(const SurfaceMesh& m, double a, double b, double c, double theta) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Points x = m.x;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d u = m.x.col(i).normalized();
    x.col(i) = R * Eigen::Vector3d(a * u(0), b * u(1), c * u(2)) + Eigen::Vector3d(3.0, -2.0, 1.0);
  }
  return x;
}

}  // namespace

TEST(ShapeMeasures, EllipsoidAxesProjectionAndInclination) {
  const SurfaceMesh m = make_sphere_mesh(2000, 1.0);
  const double a = 4.0, b = 2.5, c = 1.2;
  for (double deg : {0.0, 25.0, -40.0}) {
    const double th = deg * std::numbers::pi / 180.0;
    const ShapeMeasures s = shape_measures(m.topo, ellipsoid(m, a, b, c, th));
    // the inscribed polyhedron's volume is short of the ellipsoid's by ~0.3 % at 2000 nodes
    EXPECT_NEAR(s.semi_axes(0), a, 0.01 * a) << deg;
    EXPECT_NEAR(s.semi_axes(1), b, 0.01 * b) << deg;
    EXPECT_NEAR(s.semi_axes(2), c, 0.01 * c) << deg;
    EXPECT_NEAR(std::abs(s.axes.col(0).dot(Eigen::Vector3d(std::cos(th), std::sin(th), 0))), 1.0, 1e-6) << deg;
    EXPECT_NEAR(std::abs(s.axes.col(2)(2)), 1.0, 1e-6) << deg;
    EXPECT_NEAR(s.inclination_xy_deg, deg, 0.05) << deg;
    // seen along y: the x-z ellipse of semi-axes sqrt(a^2 cos^2 + b^2 sin^2) and c
    const double Lx = std::sqrt(a * a * std::cos(th) * std::cos(th) + b * b * std::sin(th) * std::sin(th));
    EXPECT_NEAR(s.lw_xz, Lx / c, 0.005 * Lx / c) << deg;
    EXPECT_NEAR(s.taylor_xz, (Lx - c) / (Lx + c), 0.003) << deg;
  }
  // a sphere: equal axes, no elongation
  const ShapeMeasures s = shape_measures(m.topo, ellipsoid(m, 2, 2, 2, 0));
  EXPECT_NEAR(s.lw_xz, 1.0, 1e-3);
  EXPECT_NEAR(s.taylor_xz, 0.0, 1e-3);
  EXPECT_NEAR(s.semi_axes(0) / s.semi_axes(2), 1.0, 2e-3);
  // an inside-out surface is refused
  Topology inv = m.topo;
  for (auto& t : inv.triangles) std::swap(t[1], t[2]);
  EXPECT_THROW(shape_measures(inv, m.x), std::invalid_argument);
}

TEST(ShapeMeasures, RotationRateOfARigidMotionIsExact) {
  const SurfaceMesh m = make_sphere_mesh(300, 1.0);
  const Points x = ellipsoid(m, 3.0, 2.0, 1.0, 0.3);
  const Eigen::Vector3d c0(10.0, 4.0, -3.0), v0(0.5, 0.25, -1.0);
  // about any centre, with any translation, about the axis given (normalised inside)
  for (const Eigen::Vector3d& Omega : {Eigen::Vector3d(0, 0, -0.7), Eigen::Vector3d(0.35, 0, 0)}) {
    Points v(3, x.cols());
    for (Eigen::Index i = 0; i < x.cols(); ++i) v.col(i) = v0 + Omega.cross(x.col(i) - c0);
    const Eigen::Vector3d n = Omega.normalized();
    EXPECT_NEAR(rotation_rate(x, v, n), Omega.norm(), 1e-12);
    EXPECT_NEAR(rotation_rate(x, v, 3.0 * n), Omega.norm(), 1e-12);
    EXPECT_NEAR(rotation_rate(x, v, -n), -Omega.norm(), 1e-12);
  }
  // a pure translation turns nothing
  Points v(3, x.cols());
  v.colwise() = v0;
  EXPECT_NEAR(rotation_rate(x, v, Eigen::Vector3d::UnitZ()), 0.0, 1e-15);
}

// Tank-treading: the shape stays put (an ellipse in the x-y plane, inclined), the material goes
// round it. A point at parameter phi(t) = phi0 + w t sits at R (a rho cos phi, b rho sin phi, z):
// every point takes the period 2 pi / w. The least-squares rotation rate is a weighted mean of
// the material's angular velocity about the centre, w 2ab / (a^2 + b^2); the tank-treading rate
// corrects it with the measured axes and gives w.
TEST(ShapeMeasures, RotationRateOfATankTreadingMembrane) {
  const SurfaceMesh m = make_sphere_mesh(954, 1.0);
  const double w = -0.05;  // rad/us, turning clockwise about z as in shear flow u = g y
  for (double ratio : {1.0, 1.5, 2.0}) {
    const double a = 3.0 * std::sqrt(ratio), b = 3.0 / std::sqrt(ratio);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Points x(3, m.x.cols()), v(3, m.x.cols());
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      const Eigen::Vector3d u = m.x.col(i).normalized();
      const double rho = std::hypot(u(0), u(1)), phi = std::atan2(u(1), u(0));
      x.col(i) = R * Eigen::Vector3d(a * rho * std::cos(phi), b * rho * std::sin(phi), 1.5 * u(2));
      v.col(i) = R * Eigen::Vector3d(-a * rho * std::sin(phi) * w, b * rho * std::cos(phi) * w, 0.0);
    }
    const double got = rotation_rate(x, v, Eigen::Vector3d::UnitZ());
    // the least-squares rate of this motion is w 2ab / (a^2 + b^2): 0.8 w at a / b = 2
    EXPECT_NEAR(got, w * 2 * a * b / (a * a + b * b), 3e-3 * std::abs(w)) << ratio;
    const ShapeMeasures s = shape_measures(m.topo, x);
    EXPECT_NEAR(s.l_xy / s.w_xy, a / b, 0.01 * a / b) << ratio;
    if (ratio > 1) EXPECT_NEAR(s.inclination_xy_deg, 0.4 * 180 / std::numbers::pi, 0.05) << ratio;
    // the tank-treading rate is the material's phi', whatever the elongation
    EXPECT_NEAR(tank_treading_rate(x, v, s), w, 0.01 * std::abs(w)) << ratio;
  }
}
