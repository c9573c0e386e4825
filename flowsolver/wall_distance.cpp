// The signed wall-distance table (wall_distance.hpp).
#include "wall_distance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry.hpp"

namespace rbc::flow {

namespace {
inline double sq(double a) { return a * a; }
}  // namespace

WallDistance WallDistance::from_surface(const SurfaceQuery& q, const sph::Box& box, double spacing, double band) {
  if (!(spacing > 0) || !(band > 0)) throw std::invalid_argument("WallDistance: spacing and band must be positive");
  WallDistance w;
  w.g_ = spacing;
  w.inv_g_ = 1.0 / spacing;
  w.band_ = band;
  size_t total = 1;
  for (int a = 0; a < 3; ++a) {
    w.lo_[a] = box.lo[a];
    const double cells = std::ceil(box.length(a) / spacing - 1e-9);
    if (!(cells >= 1) || cells > 1e5) throw std::invalid_argument("WallDistance: box axis " + std::to_string(a) + " does not fit a table");
    w.n_[a] = static_cast<int>(cells) + 1;
    total *= static_cast<size_t>(w.n_[a]);
  }
  if (total > (size_t{1} << 28)) throw std::invalid_argument("WallDistance: table of " + std::to_string(total) + " nodes is too large");
  w.s_.assign(total, static_cast<float>(band));
  const int nx = w.n_[0], ny = w.n_[1], nz = w.n_[2];
#pragma omp parallel for schedule(dynamic, 1) collapse(2)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = w.lo_[0] + i * spacing, y = w.lo_[1] + j * spacing, z = w.lo_[2] + k * spacing;
        const double d = q.signed_distance(x, y, z);
        if (std::abs(d) >= band) continue;
        w.s_[(static_cast<size_t>(k) * ny + j) * nx + i] = static_cast<float>(d);
      }
  return w;
}

WallDistance WallDistance::from_profile(const CapillaryProfile& prof) {
  WallDistance w;
  w.profile_ = prof;
  w.segments_ = prof.segments();
  if (w.segments_.empty()) throw std::invalid_argument("WallDistance: the capillary profile has no segments");
  return w;
}

double WallDistance::eval_profile(double x, double y, double z, double* grad) const {
  // squared distances compared, one root at the end (std::hypot guards against overflow, which
  // um-sized coordinates cannot reach, at several times the cost)
  const double r = std::sqrt(y * y + z * z);
  double best2 = 1e300, qx = x, qr = r;
  for (const auto& sg : segments_) {
    double nx, nr;
    if (!sg.arc) {  // nearest point of the line segment
      const double ex = sg.x1 - sg.x0, er = sg.r1 - sg.r0, ee = ex * ex + er * er;
      const double t = ee > 0 ? std::clamp(((x - sg.x0) * ex + (r - sg.r0) * er) / ee, 0.0, 1.0) : 0.0;
      nx = sg.x0 + t * ex;
      nr = sg.r0 + t * er;
    } else {  // of the arc (less than a half circle): on it where the direction from its centre lies between its ends
      const double ax = sg.x0 - sg.cx, ar = sg.r0 - sg.cr, bx = sg.x1 - sg.cx, br = sg.r1 - sg.cr;
      const double px = x - sg.cx, pr = r - sg.cr, pn = std::sqrt(px * px + pr * pr);
      const double ab = ax * br - ar * bx, ap = ax * pr - ar * px, pb = px * br - pr * bx;
      if (pn > 0 && ap * ab >= 0 && pb * ab >= 0) {
        const double R = std::sqrt(ax * ax + ar * ar);
        nx = sg.cx + R * px / pn;
        nr = sg.cr + R * pr / pn;
      } else if (sq(x - sg.x0) + sq(r - sg.r0) < sq(x - sg.x1) + sq(r - sg.r1)) {
        nx = sg.x0, nr = sg.r0;
      } else {
        nx = sg.x1, nr = sg.r1;
      }
    }
    const double d2 = sq(x - nx) + sq(r - nr);
    if (d2 < best2) best2 = d2, qx = nx, qr = nr;
  }
  const double best = std::sqrt(best2);
  const double sign = r < profile_->radius(std::clamp(x, 0.0, profile_->params().length)) ? 1.0 : -1.0;
  if (grad) {
    const double gx = best > 0 ? sign * (x - qx) / best : 0.0, gr = best > 0 ? sign * (r - qr) / best : 0.0;
    grad[0] = gx;
    grad[1] = r > 0 ? gr * y / r : 0.0;
    grad[2] = r > 0 ? gr * z / r : 0.0;
  }
  return sign * best;
}

WallDistance WallDistance::plates(double half_height) {
  WallDistance w;
  w.plates_ = true;
  w.half_height_ = half_height;
  return w;
}

double WallDistance::eval(double x, double y, double z, double* grad) const {
  if (plates_) {
    if (grad) {
      grad[0] = grad[2] = 0;
      grad[1] = y > 0 ? -1.0 : 1.0;
    }
    return half_height_ - std::abs(y);
  }
  if (profile_) return eval_profile(x, y, z, grad);
  const double p[3] = {x, y, z};
  int c[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    const double u = std::clamp((p[a] - lo_[a]) * inv_g_, 0.0, static_cast<double>(n_[a] - 1));
    c[a] = std::min(static_cast<int>(u), n_[a] - 2);
    f[a] = u - c[a];
  }
  const size_t nx = static_cast<size_t>(n_[0]), nxy = nx * static_cast<size_t>(n_[1]);
  const float* s = s_.data() + static_cast<size_t>(c[2]) * nxy + static_cast<size_t>(c[1]) * nx + static_cast<size_t>(c[0]);
  // corners v[dz][dy][dx]
  const double v000 = s[0], v001 = s[1], v010 = s[nx], v011 = s[nx + 1];
  const double v100 = s[nxy], v101 = s[nxy + 1], v110 = s[nxy + nx], v111 = s[nxy + nx + 1];
  const double fx = f[0], fy = f[1], fz = f[2];
  // along x, then y, then z
  const double a00 = v000 + fx * (v001 - v000), a01 = v010 + fx * (v011 - v010);
  const double a10 = v100 + fx * (v101 - v100), a11 = v110 + fx * (v111 - v110);
  const double b0 = a00 + fy * (a01 - a00), b1 = a10 + fy * (a11 - a10);
  if (grad) {
    const double dx0 = (1 - fy) * (v001 - v000) + fy * (v011 - v010);
    const double dx1 = (1 - fy) * (v101 - v100) + fy * (v111 - v110);
    grad[0] = ((1 - fz) * dx0 + fz * dx1) * inv_g_;
    grad[1] = ((1 - fz) * (a01 - a00) + fz * (a11 - a10)) * inv_g_;
    grad[2] = (b1 - b0) * inv_g_;
  }
  return b0 + fz * (b1 - b0);
}

}  // namespace rbc::flow
