#include "seeding.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rbc::flow {

using sph::Species;

SurfaceLattice surface_lattice(const WallSurface& s, double dp_req, int layers, bool periodic_x) {
  SurfaceLattice L;
  const Eigen::Vector3d lo = s.x.rowwise().minCoeff(), hi = s.x.rowwise().maxCoeff();
  L.dp = dp_req;
  const double band = layers * dp_req;
  if (periodic_x) {
    const double len = hi(0) - lo(0);
    L.nx = std::max(1, static_cast<int>(std::lround(len / dp_req)));
    L.dp = len / L.nx;
    L.x0 = lo(0);
    if (std::abs(L.dp - dp_req) > 1e-12 * dp_req) {
      std::ostringstream note;
      note << "dp adjusted from " << dp_req << " to " << L.dp << " um so that " << L.nx
           << " particles span the periodic length " << len << " um. ";
      L.note = note.str();
    }
  } else {
    L.nx = static_cast<int>(std::ceil((hi(0) - lo(0) + 2 * band) / L.dp));
    L.x0 = 0.5 * (lo(0) + hi(0)) - 0.5 * L.nx * L.dp;
  }
  // y, z: lattice symmetric about the centre of the bounding box
  L.cy = 0.5 * (lo(1) + hi(1));
  L.cz = 0.5 * (lo(2) + hi(2));
  L.hy = static_cast<int>(std::ceil((0.5 * (hi(1) - lo(1)) + band) / L.dp));
  L.hz = static_cast<int>(std::ceil((0.5 * (hi(2) - lo(2)) + band) / L.dp));
  L.box.lo = {L.x0, L.cy - L.hy * L.dp, L.cz - L.hz * L.dp};
  L.box.hi = {periodic_x ? hi(0) : L.x0 + L.nx * L.dp, L.cy + L.hy * L.dp, L.cz + L.hz * L.dp};
  L.box.periodic = {periodic_x, false, false};
  return L;
}

Seeded seed_surface(const WallSurface& s, const SurfaceQuery& q, double dp_req, int layers, bool periodic_x,
                    double fluid_rho0, double wall_rho0) {
  const SurfaceLattice L = surface_lattice(s, dp_req, layers, periodic_x);
  Seeded out;
  out.box = L.box;
  const double dp = L.dp, x0 = L.x0, cy = L.cy, cz = L.cz;
  const int nx = L.nx, hy = L.hy, hz = L.hz;
  const double m_f = fluid_rho0 * dp * dp * dp, m_w = wall_rho0 * dp * dp * dp;
  // classify the lattice in parallel (CGAL queries are read-only), then append in lattice order
  const long ny = 2L * hy, nz = 2L * hz, total = static_cast<long>(nx) * ny * nz;
  std::vector<std::uint8_t> kind(total, 0);  // 0 none, 1 fluid, 2 wall
  const double wall_depth = layers * dp;
#pragma omp parallel for schedule(dynamic, 4096)
  for (long n = 0; n < total; ++n) {
    const long i = n % nx, j = (n / nx) % ny - hy, k = n / (static_cast<long>(nx) * ny) - hz;
    const double x = x0 + (i + 0.5) * dp, y = cy + (j + 0.5) * dp, z = cz + (k + 0.5) * dp;
    if (q.inside(x, y, z)) kind[n] = 1;
    else if (q.distance(x, y, z) <= wall_depth) kind[n] = 2;
  }
  for (long n = 0; n < total; ++n) {
    if (!kind[n]) continue;
    const long i = n % nx, j = (n / nx) % ny - hy, k = n / (static_cast<long>(nx) * ny) - hz;
    const double x = x0 + (i + 0.5) * dp, y = cy + (j + 0.5) * dp, z = cz + (k + 0.5) * dp;
    if (kind[n] == 1) {
      out.particles.add(x, y, z, Species::plasma, m_f, fluid_rho0);
      ++out.fluid;
    } else {
      out.particles.add(x, y, z, Species::wall, m_w, wall_rho0);
      ++out.wall;
    }
  }
  out.dp = dp;
  out.note = L.note;
  if (out.fluid == 0) throw std::runtime_error("seeding: no fluid particle inside the wall surface");
  return out;
}

Seeded seed_channel(const ChannelParams& c, double dp_req, int layers, double fluid_rho0, double wall_rho0) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  need(c.length > 0 && c.height > 0 && c.width > 0, "channel.length, channel.height and channel.width must be positive");
  Seeded out;
  const int ny = std::max(1, static_cast<int>(std::lround(c.height / dp_req)));
  const double dp = c.height / ny;
  const int nx = std::max(1, static_cast<int>(std::lround(c.length / dp)));
  const int nz = std::max(1, static_cast<int>(std::lround(c.width / dp)));
  std::ostringstream note;
  if (std::abs(dp - dp_req) > 1e-12 * dp_req) note << "dp adjusted from " << dp_req << " to " << dp << " um (height / " << ny << "). ";
  if (std::abs(nx * dp - c.length) > 1e-9 || std::abs(nz * dp - c.width) > 1e-9)
    note << "periodic lengths set to " << nx * dp << " x " << nz * dp << " um (whole lattice cells). ";
  const double m_f = fluid_rho0 * dp * dp * dp, m_w = wall_rho0 * dp * dp * dp;
  const double H2 = 0.5 * c.height;
  for (int k = 0; k < nz; ++k)
    for (int j = -layers; j < ny + layers; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = (i + 0.5) * dp, y = -H2 + (j + 0.5) * dp, z = (k + 0.5) * dp;
        if (j >= 0 && j < ny) {
          out.particles.add(x, y, z, Species::plasma, m_f, fluid_rho0);
          ++out.fluid;
        } else {
          const size_t w = out.particles.size();
          out.particles.add(x, y, z, Species::wall, m_w, wall_rho0);
          out.particles.wvx[w] = (j < 0 ? -1.0 : 1.0) * c.plate_velocity;
          ++out.wall;
        }
      }
  out.box.lo = {0.0, -H2 - layers * dp, 0.0};
  out.box.hi = {nx * dp, H2 + layers * dp, nz * dp};
  out.box.periodic = {true, false, true};
  out.dp = dp;
  out.note = note.str();
  return out;
}

}  // namespace rbc::flow
