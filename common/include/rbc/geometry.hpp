#pragma once
// Small geometric kernels with their analytic gradients, shared by all membrane terms and
// measures. Each is written once here; the terms only combine them.
#include <Eigen/Dense>
#include <cmath>

#include "rbc/mesh.hpp"

namespace rbc::geom {

using Vec3 = Eigen::Vector3d;

inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

// dA/da, dA/db, dA/dc of the triangle's area.
inline void triangle_area_grad(const Vec3& a, const Vec3& b, const Vec3& c, Vec3& ga, Vec3& gb,
                               Vec3& gc) {
  const Vec3 N = (b - a).cross(c - a);
  const Vec3 n = N / N.norm();
  ga = 0.5 * (b - c).cross(n);
  gb = 0.5 * (c - a).cross(n);
  gc = 0.5 * (a - b).cross(n);
}

// f -= c * dA/dx for the three nodes of triangle t (adds the force of an energy whose
// derivative with respect to the triangle's area is c).
inline void add_area_force(const Triangle& t, ConstPointsRef x, double c, PointsRef f) {
  Vec3 ga, gb, gc;
  triangle_area_grad(x.col(t[0]), x.col(t[1]), x.col(t[2]), ga, gb, gc);
  f.col(t[0]) -= c * ga;
  f.col(t[1]) -= c * gb;
  f.col(t[2]) -= c * gc;
}

// Signed volume contribution of an outward triangle: (1/6) a . (b x c).
inline double triangle_volume(const Vec3& a, const Vec3& b, const Vec3& c) {
  return a.dot(b.cross(c)) / 6.0;
}

// Signed angle between the outward normals of t1 = (i, j, k) and t2 = (j, i, l):
// positive where the surface is convex, 0 when flat. atan2 keeps it accurate near flat.
inline double dihedral_angle(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl) {
  const Vec3 e = xj - xi;
  const Vec3 n1 = e.cross(xk - xi);
  const Vec3 n2 = (xi - xj).cross(xl - xj);
  const double sin_part = n1.cross(n2).dot(e) / e.norm();
  return std::atan2(sin_part, n1.dot(n2));
}

// Gradient of dihedral_angle with respect to the four nodes.
inline void dihedral_angle_grad(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl,
                                Vec3& gi, Vec3& gj, Vec3& gk, Vec3& gl) {
  const Vec3 e = xj - xi;
  const double len = e.norm();
  const Vec3 n1 = e.cross(xk - xi);   // |n1| = 2 A1
  const Vec3 n2 = (xi - xj).cross(xl - xj);
  // Moving a wing node along its triangle's normal by d rotates that triangle by d / h,
  // h = 2A / len its height over the edge; moving it outward flattens a convex hinge.
  gk = -len / n1.squaredNorm() * n1;
  gl = -len / n2.squaredNorm() * n2;
  // Edge nodes: split by where each wing node's foot lies along the edge.
  const double tk = (xk - xi).dot(e) / (len * len);
  const double tl = (xl - xi).dot(e) / (len * len);
  gi = -((1.0 - tk) * gk + (1.0 - tl) * gl);
  gj = -(tk * gk + tl * gl);
}

inline double hinge_angle(const Hinge& h, ConstPointsRef x) {
  return dihedral_angle(x.col(h.i), x.col(h.j), x.col(h.k), x.col(h.l));
}

}  // namespace rbc::geom
