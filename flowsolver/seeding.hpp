#pragma once
// Seeding: fluid particles on a cubic lattice of spacing dp inside the wall, boundary
// particles in layers outside it (deep enough to cover the kernel support).
#include <string>

#include "geometry.hpp"
#include "rbc/sph/box.hpp"
#include "rbc/sph/particles.hpp"

namespace rbc::flow {

struct Seeded {
  sph::ParticleSet particles;
  sph::Box box;
  double dp = 0;  // the spacing actually used (periodic lengths must hold a whole number)
  size_t fluid = 0, wall = 0;
  std::string note;  // adjustments made, for the log
};

// The lattice of seed_surface: its x origin and count, its y, z centre and half counts, the
// spacing used and the box (a function of the surface's bounding box alone: a resumed run
// rebuilds it without seeding).
struct SurfaceLattice {
  double dp = 0, x0 = 0, cy = 0, cz = 0;
  int nx = 0, hy = 0, hz = 0;
  sph::Box box;
  std::string note;  // the dp adjustment, if any
};
SurfaceLattice surface_lattice(const WallSurface& s, double dp, int layers, bool periodic_x);

// Walls around a closed surface. If `periodic_x`, the lattice spans [x_lo, x_hi) along x
// exactly (dp adjusted to divide the length) and the wall layers wrap across the seam.
Seeded seed_surface(const WallSurface& s, const SurfaceQuery& q, double dp, int layers, bool periodic_x,
                    double fluid_rho0, double wall_rho0);

// Shear / Poiseuille channel: plates at y = +-H/2 moving at +-v along x; periodic in x and z.
struct ChannelParams {
  double length, height, width, plate_velocity;
};
Seeded seed_channel(const ChannelParams& c, double dp, int layers, double fluid_rho0, double wall_rho0);

}  // namespace rbc::flow
