#pragma once
// Signed distance to the wall surface, positive on the fluid side, with its gradient (the unit
// normal pointing into the fluid), for per-step queries of many particles: exact for the
// stenosed capillary (its analytic profile) and the channel's plates; for a user's closed
// surface a table on a regular grid, trilinear between its nodes, made once from CGAL.
#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "geometry.hpp"
#include "rbc/sph/box.hpp"

namespace rbc::flow {

class WallDistance {
 public:
  // A closed surface's table over `box` at `spacing` (um), from CGAL's signed distance. Exact
  // (to the trilinear interpolation) within `band` of the surface; beyond it the table holds
  // +band on either side, so a query there reads "far from the wall".
  static WallDistance from_surface(const SurfaceQuery& q, const sph::Box& box, double spacing, double band);
  // The stenosed capillary: exact, from its analytic profile (a surface of revolution about x:
  // the distance is the one in the (x, r) half-plane to the profile's lines and arcs).
  static WallDistance from_profile(const CapillaryProfile& prof);
  // Two plates at y = +-half_height (the shear channel): s = half_height - |y|.
  static WallDistance plates(double half_height);

  // s(x) and, if grad is not null, grad s (table: trilinear, continuous s, grad s continuous
  // within a grid cell; points outside the table are clamped onto it).
  double eval(double x, double y, double z, double* grad) const;
  size_t nodes() const { return s_.size(); }  // of the table (0: exact)

 private:
  bool plates_ = false;
  double half_height_ = 0;
  std::optional<CapillaryProfile> profile_;
  std::vector<CapillaryProfile::Segment> segments_;
  double eval_profile(double x, double y, double z, double* grad) const;
  std::array<double, 3> lo_{};
  std::array<int, 3> n_{};  // nodes per axis
  double g_ = 0, inv_g_ = 0, band_ = 0;
  std::vector<float> s_;  // node (i, j, k) at (k * n_[1] + j) * n_[0] + i
};

}  // namespace rbc::flow
