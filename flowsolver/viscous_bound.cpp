// The stability bound of the explicit viscous step (README, "Time step"): a Gershgorin estimate
// of the largest eigenvalue of the discrete Morris viscous operator on the current particles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <omp.h>

#include "sph_solver.hpp"

namespace rbc::flow {

// The viscous term of particle i is dv_i/dt = -sum_j K_ij (v_i - v_j) with
//   K_ij = V_j (mu_i + mu_j) |W'(r_ij)| / (r_ij rho_i)  >= 0.
// A wall partner's velocity is mirrored (Adami), v_w = 2 v_wall - sum_k w_wk v_k with weights
// summing to 1, so its pair adds K_iw to i's diagonal and K_iw w_wk to the others of i's row.
// Every row of the operator therefore has absolute sum G_i = 2 sum_j K_ij, and by Gershgorin's
// theorem every eigenvalue lies in a disc of centre d_i and radius G_i - d_i <= d_i. The
// kick-drift-kick step advances the viscous part as v <- (1 - dt L) v (the forces are taken
// from the half-step velocities), which is stable when every such disc, scaled by dt, lies
// in the disc |1 - z| <= 1: dt G_i <= 2 for every i. With dt = visc h^2 / nu_max that is
//   visc <= 2 nu_max / (h^2 max_i G_i),
// the number returned. A sufficient bound: on a cubic lattice at h = 1.3 dp (Wendland C2) it
// is 0.1766 while the lattice's true limit (its largest Fourier eigenvalue) is 0.2985.
double SphSolver::viscous_bound() const {
  const size_t n = p_.size();
  const int nt = omp_get_max_threads();
  std::vector<std::vector<double>> part(static_cast<size_t>(nt), std::vector<double>(n, 0.0));
  const double mu_wall = prm_.species[static_cast<int>(sph::Species::plasma)].mu;
#pragma omp parallel num_threads(nt)
  {
    auto& G = part[static_cast<size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (p_.is_wall(i)) continue;
      const auto nb = list_.of(i);
      const size_t nf = list_.split(i);  // fluid partners (half list), then walls
      const double mu_i = mu_explicit_of(p_.species[i]);  // the pair loop's
      for (size_t k = 0; k < nb.size(); ++k) {
        const size_t j = nb[k];
        const double dx = box_.wrap_delta(0, p_.x[i] - p_.x[j]), dy = box_.wrap_delta(1, p_.y[i] - p_.y[j]),
                     dz = box_.wrap_delta(2, p_.z[i] - p_.z[j]);
        const double F = std::abs(kernel_.grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz)));
        if (F == 0) continue;
        const bool wall = k >= nf;
        const double mu_j = wall ? mu_wall : mu_explicit_of(p_.species[j]);
        G[i] += 2.0 * (p_.m[j] / p_.rho[j]) * (mu_i + mu_j) * F / p_.rho[i];
        if (!wall) G[j] += 2.0 * (p_.m[i] / p_.rho[i]) * (mu_i + mu_j) * F / p_.rho[j];
      }
    }
  }
  double g_max = 0;
#pragma omp parallel for reduction(max : g_max)
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    double g = 0;
    for (const auto& G : part) g += G[i];
    g_max = std::max(g_max, g);
  }
  const double nu = nu_max();  // the one the step's viscous limit uses
  if (g_max == 0 || nu == 0) return std::numeric_limits<double>::infinity();
  return 2.0 * nu / (prm_.h * prm_.h * g_max);
}

}  // namespace rbc::flow
