#pragma once
// What shear experiments measure on a tank-treading cell (issue #36): the ellipsoid of inertia
// of the volume the membrane encloses, its long and short axes as seen along the velocity
// gradient (the flow-vorticity plane), its inclination to the flow in the shear plane, and the
// rotation rate of the membrane's material about the vorticity axis. Frame of the shear
// channel: x the flow, y the velocity gradient, z the vorticity.
#include <Eigen/Dense>

#include "rbc/mesh.hpp"

namespace rbc {

struct ShapeMeasures {
  // Semi-axes a >= b >= c of the solid ellipsoid with the enclosed volume's second moments
  // (a solid ellipsoid gives its own: S = diag(a^2, b^2, c^2) / 5 in its frame), um.
  Eigen::Vector3d semi_axes{0, 0, 0};
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // column k: the direction of semi_axes(k)
  // The projection on the flow-vorticity (x-z) plane: the ellipse with the x-z block of the
  // second moments (a solid ellipsoid's exact projection). Long over short axis, and the Taylor
  // deformation (L - W) / (L + W).
  double lw_xz = 1, taylor_xz = 0;
  // The angle of the shear-plane (x-y) projection's long axis to the flow (x), in (-90, 90]
  // degrees; > 0 towards +y.
  double inclination_xy_deg = 0;
  // The semi-axes of the shear-plane (x-y) projection, long and short (um).
  double l_xy = 0, w_xy = 0;
};

// The measures of the closed, outward-oriented surface (t, x). Throws std::invalid_argument if
// it encloses no positive volume.
ShapeMeasures shape_measures(const Topology& t, ConstPointsRef x);

// The rigid rotation rate about `axis` (normalised inside) that fits the velocities v of the
// points x best (least squares, about their mean and relative to their mean velocity):
//   Omega = sum_i ((x_i - xm) x (v_i - vm)) . n / sum_i |(x_i - xm) perpendicular to n|^2.
// Exact for a rigid rotation about `axis` (any centre, any translation); for a tank-treading membrane, the mean angular velocity of its
// material about the cell's centre. Units of v over those of x (um/us per um: rad/us). Sign:
// right-handed about `axis` (in shear flow u = g y the vorticity is -g along z, so a
// tank-treading cell turns at a negative rate about +z).
double rotation_rate(ConstPointsRef x, ConstPointsRef v, const Eigen::Vector3d& axis);

// The tank-treading rate (rad per unit time, about +z): the rate phi' at which the material goes
// round the cell in Keller & Skalak's kinematics (every point on an ellipse similar to the
// shear-plane projection's, x = L rho cos phi, y = W rho sin phi in its axes, at one phi'),
// from the least-squares rotation rate, which is phi' 2 L W / (L^2 + W^2) for such a motion:
//   rate = rotation_rate(x, v, z) (L^2 + W^2) / (2 L W),  L, W = s.l_xy, s.w_xy.
// The tank-treading frequency is |rate| / (2 pi); for a rigid rotation of a round cell, its rate.
double tank_treading_rate(ConstPointsRef x, ConstPointsRef v, const ShapeMeasures& s);

}  // namespace rbc
