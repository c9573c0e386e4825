// The wall penalty (wall_penalty.hpp).
#include "wall_penalty.hpp"

#include <cstddef>
#include <stdexcept>

namespace rbc::flow {

WallPenalty::WallPenalty(const WallDistance& d, double accel, double depth, double margin)
    : d_(d), k_(accel), delta_(depth), margin_(margin) {
  if (!(accel > 0) || !(depth > 0) || !(margin >= 0)) throw std::invalid_argument("WallPenalty: strength and depth must be positive");
}

double WallPenalty::acceleration(double s) const {
  if (s >= 0) return 0;
  const double u = s / delta_;
  return k_ * u * u;
}

double WallPenalty::potential(double s) const {
  if (s >= 0) return 0;
  const double u = -s / delta_;
  return k_ * delta_ / 3 * u * u * u;
}

void WallPenalty::rebuild(const sph::ParticleSet& p) {
  // the distances in parallel (one flag per particle), then the candidates in index order
  const auto n = static_cast<std::ptrdiff_t>(p.size());
  near_.assign(p.size(), 0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const auto i = static_cast<size_t>(k);
    near_[i] = !p.is_wall(i) && d_.eval(p.x0[i], p.y0[i], p.z0[i], nullptr) < margin_;
  }
  cand_.clear();
  for (size_t i = 0; i < p.size(); ++i)
    if (near_[i]) cand_.push_back(static_cast<std::uint32_t>(i));
}

void WallPenalty::add_forces(sph::ParticleSet& p) const {
  const auto n = static_cast<std::ptrdiff_t>(cand_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const size_t i = cand_[static_cast<size_t>(k)];
    double g[3];
    const double s = d_.eval(p.x[i], p.y[i], p.z[i], g);
    if (s >= 0) continue;
    const double f = p.m[i] * acceleration(s);
    p.fx[i] += f * g[0];
    p.fy[i] += f * g[1];
    p.fz[i] += f * g[2];
  }
}

}  // namespace rbc::flow
