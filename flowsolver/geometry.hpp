#pragma once
// Wall geometries: the stenosed capillary (analytic profile, built as a gmsh surface), a
// user's closed surface (STL / gmsh .msh read through gmsh), and the shear channel (analytic).
#include <memory>
#include <string>
#include <vector>

#include "rbc/mesh.hpp"

namespace rbc::flow {

// Tube along x from 0 to L. Inlet/outlet radii r_in/r_out, constriction radius r_c. Each
// transition is a concave then a convex arc of radius R, tangent to each other and to the
// straight walls; the narrowest point (or the centre of the straight narrow section of length
// l) is at x_c.
struct CapillaryParams {
  double length, d_in, d_out, d_c, corner_radius, narrow_length, constriction_x;
};

class CapillaryProfile {
 public:
  // Throws std::invalid_argument with the reason for impossible geometry.
  explicit CapillaryProfile(const CapillaryParams& p);
  double radius(double x) const;
  const CapillaryParams& params() const { return p_; }
  double transition_in_length() const { return t_in_; }
  double transition_out_length() const { return t_out_; }
  double narrow_start() const { return p_.constriction_x - 0.5 * p_.narrow_length; }
  double narrow_end() const { return p_.constriction_x + 0.5 * p_.narrow_length; }
  double min_radius() const { return 0.5 * p_.d_c; }
  double max_radius() const;

  // Profile as a chain of segments (line or arc) in the (x, r) plane, for gmsh.
  struct Segment {
    double x0, r0, x1, r1;
    bool arc;
    double cx, cr;  // arc centre
  };
  std::vector<Segment> segments() const;

 private:
  CapillaryParams p_;
  double t_in_ = 0, t_out_ = 0;
};

// A closed, outward-oriented triangulated wall surface. `cap[t]` marks triangles of the end
// caps of a periodic tube: they serve the inside test only (no wall particles, no distance).
struct WallSurface {
  Points x;
  std::vector<Triangle> triangles;
  std::vector<std::uint8_t> cap;
};

// gmsh (OpenCASCADE): revolve the profile about the x axis, mesh with element size `h`.
WallSurface build_capillary_surface(const CapillaryProfile& prof, double mesh_size);
// STL or gmsh .msh through gmsh. If `periodic_x`, the triangles lying on the planes of the
// smallest and largest x are caps.
// Every node is checked finite and within +-1e6 um (else std::runtime_error naming the file
// and the node); an STL file's coordinates are checked before gmsh reads it.
WallSurface load_surface(const std::string& path, bool periodic_x);
// An STL file checked before gmsh sees it: its vertex coordinates (ASCII or binary) finite and
// within +-1e6 um (gmsh aborts on a NaN), and a binary file's triangle counts consistent with its
// size (gmsh allocates what a header asks for: 842 million triangles for 127 bytes); other files
// pass. Throws std::runtime_error naming the file, the line (ASCII) or triangle (binary).
void check_stl_coordinates(const std::string& path);
// Orients a closed triangle soup consistently and outward (positive volume). Merges nodes
// closer than `merge_tol`. Throws if the surface is not closed and manifold.
WallSurface orient_closed_surface(Points x, std::vector<Triangle> tris, double merge_tol);

// Inside test and distance to the wall (CGAL AABB trees). Distances ignore cap triangles.
class SurfaceQuery {
 public:
  explicit SurfaceQuery(const WallSurface& s);
  ~SurfaceQuery();
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;
  bool inside(double x, double y, double z) const;
  double distance(double x, double y, double z) const;  // to the nearest non-cap triangle
  // distance with its sign: positive inside (the fluid side), negative outside
  double signed_distance(double x, double y, double z) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rbc::flow
