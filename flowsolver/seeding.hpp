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
