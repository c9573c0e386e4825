#include "seeding.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rbc::flow {

using sph::Species;

Seeded seed_surface(const WallSurface& s, const SurfaceQuery& q, double dp_req, int layers, bool periodic_x,
                    double fluid_rho0, double wall_rho0) {
  Seeded out;
  const Eigen::Vector3d lo = s.x.rowwise().minCoeff(), hi = s.x.rowwise().maxCoeff();
  double dp = dp_req;
  const double band = layers * dp_req;
  std::ostringstream note;
  int nx;
  double x0;
  if (periodic_x) {
    const double L = hi(0) - lo(0);
    nx = std::max(1, static_cast<int>(std::lround(L / dp_req)));
    dp = L / nx;
    x0 = lo(0);
    if (std::abs(dp - dp_req) > 1e-12 * dp_req)
      note << "dp adjusted from " << dp_req << " to " << dp << " um so that " << nx << " particles span the periodic length " << L << " um. ";
    out.box.lo[0] = lo(0);
    out.box.hi[0] = hi(0);
    out.box.periodic[0] = true;
  } else {
    nx = static_cast<int>(std::ceil((hi(0) - lo(0) + 2 * band) / dp));
    x0 = 0.5 * (lo(0) + hi(0)) - 0.5 * nx * dp;
  }
  // y, z: lattice symmetric about the centre of the bounding box
  const double cy = 0.5 * (lo(1) + hi(1)), cz = 0.5 * (lo(2) + hi(2));
  const int hy = static_cast<int>(std::ceil((0.5 * (hi(1) - lo(1)) + band) / dp));
  const int hz = static_cast<int>(std::ceil((0.5 * (hi(2) - lo(2)) + band) / dp));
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
  for (int a = 1; a < 3; ++a) {
    out.box.lo[a] = (a == 1 ? cy - hy * dp : cz - hz * dp);
    out.box.hi[a] = (a == 1 ? cy + hy * dp : cz + hz * dp);
  }
  if (!periodic_x) {
    out.box.lo[0] = x0;
    out.box.hi[0] = x0 + nx * dp;
  }
  out.dp = dp;
  out.note = note.str();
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
