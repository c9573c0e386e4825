// The excess viscosity in sub-steps (sph.viscosity_substeps; README, "Time step: the
// cytoplasm's viscosity in sub-steps").
//
// The Morris viscous term of particle i is dv_i/dt = -sum_j K_ij (v_i - v_j) with
// K_ij = V_j (mu_i + mu_j) |W'(r)| / (r rho_i). Each species' viscosity splits into the explicit
// part min(mu, mu_explicit), computed in the pair loop, and the excess e = mu - min(mu, mu_explicit);
// the excess pairs (e_i + e_j > 0: the cytoplasm's, with its membrane nodes, with the plasma
// across the membrane and with walls near it) form the operator of this file,
//   dv_i/dt = -sum_j k_ij (v_i - v_j),  k_ij = c_ij / m_i,  c_ij = V_i V_j (e_i + e_j) |W'(r)| / r,
// c_ij symmetric, so the exchange conserves momentum (wall partners: their mirrored velocity,
// held; one-sided, like the pair loop's wall pairs). The kick-drift-kick step takes its forces
// at the half-step velocities v and advances them over dt to v + dt a. After the step's forces,
// the operator alone is advanced over dt from u0 = v + dt a (every other term's result) in m
// equal explicit sub-steps, u <- u + tau (sum_j k_ij (u_j - u_i)), with tau d_i <= 1 for every
// row (d_i = sum_j k_ij): each new u_i is then a convex combination of old ones, so the
// sub-steps are stable and monotone for any configuration. The effect enters the step as the
// acceleration (u - u0) / dt, which the step applies as it applies the pair loop's (half in this
// step's last kick, half in the next step's first) and a checkpoint stores with the rest: the
// velocity then advances by the product of the two updates, v -> F (v + dt a).
#include <algorithm>
#include <cmath>
#include <cstring>

#include <omp.h>

#include "sph_solver.hpp"

namespace rbc::flow {

double SphSolver::mu_explicit_of(int k) const {
  const double mu = prm_.species[k].mu;
  return prm_.mu_explicit > 0 ? std::min(mu, prm_.mu_explicit) : mu;
}

void SphSolver::build_excess_operator() {
  auto& E = excess_;
  E.active = false;
  E.rows.clear();
  E.off.assign(1, 0);
  E.col.clear();
  if (prm_.mu_explicit <= 0) return;
  std::array<double, sph::kNumSpecies> e{};
  bool any = false;
  for (int k = 0; k < sph::kNumSpecies; ++k) {
    e[k] = k == static_cast<int>(sph::Species::wall) ? 0.0 : mu_excess_of(k);
    any = any || (present_[k] && e[k] > 0);
  }
  if (!any) return;
  E.active = true;
  const size_t n = p_.size();
  // partners of each fluid particle with a positive excess pair, from the half lists: fluid
  // pairs both ways, wall pairs one way
  std::vector<std::uint32_t> count(n, 0);
  const auto ex = [&](size_t i) { return e[p_.species[i]]; };
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    const auto nb = list_.of(i);
    const size_t nf = list_.split(i);
    const double ei = ex(i);
    for (size_t k = 0; k < nb.size(); ++k) {
      const size_t j = nb[k];
      if (k < nf) {
        if (ei + ex(j) > 0) ++count[i], ++count[j];
      } else if (ei > 0) {
        ++count[i];
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (count[i] == 0) continue;
    E.rows.push_back(static_cast<std::uint32_t>(i));
    E.off.push_back(E.off.back() + count[i]);
  }
  E.col.resize(E.off.back());
  // fill: the fluid partners of row i in the order of the lists (j < i seen in j's list
  // earlier, then i's own), then its wall partners
  std::vector<std::uint64_t> pos(n, 0), wpos(n, 0);
  for (size_t r = 0; r < E.rows.size(); ++r) {
    const size_t i = E.rows[r];
    const size_t nw = ex(i) > 0 ? list_.of(i).size() - list_.split(i) : 0;
    pos[i] = E.off[r];
    wpos[i] = E.off[r + 1] - nw;
  }
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    const auto nb = list_.of(i);
    const size_t nf = list_.split(i);
    const double ei = ex(i);
    for (size_t k = 0; k < nb.size(); ++k) {
      const auto j = static_cast<std::uint32_t>(nb[k]);
      if (k < nf) {
        if (ei + ex(j) > 0) {
          E.col[pos[i]++] = j;
          E.col[pos[j]++] = static_cast<std::uint32_t>(i);
        }
      } else if (ei > 0) {
        E.col[wpos[i]++] = j;
      }
    }
  }
  E.k.assign(E.col.size(), 0.0);
  E.next.assign(3 * E.rows.size(), 0.0);
}

void SphSolver::excess_viscosity(double dt) {
  auto& E = excess_;
  if (!E.active || E.rows.empty() || dt <= 0) return;
  const size_t n = p_.size(), nr = E.rows.size();
  std::array<double, sph::kNumSpecies> e{};
  for (int k = 0; k < sph::kNumSpecies; ++k) e[k] = k == static_cast<int>(sph::Species::wall) ? 0.0 : mu_excess_of(k);
  // coefficients of this step (double precision; c_ij computed from the pair in index order,
  // so that c_ij and c_ji are the same number)
  double dmax = 0;
#pragma omp parallel for schedule(static) reduction(max : dmax)
  for (size_t r = 0; r < nr; ++r) {
    const size_t i = E.rows[r];
    const double inv_m = 1.0 / p_.m[i];
    double d = 0;
    for (std::uint64_t q = E.off[r]; q < E.off[r + 1]; ++q) {
      const size_t j = E.col[q];
      const size_t a = std::min(i, j), b = std::max(i, j);
      const double dx = box_.wrap_delta(0, p_.x[a] - p_.x[b]), dy = box_.wrap_delta(1, p_.y[a] - p_.y[b]),
                   dz = box_.wrap_delta(2, p_.z[a] - p_.z[b]);
      const double F = std::abs(kernel_.grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz)));
      const double c = (p_.m[a] / p_.rho[a]) * (p_.m[b] / p_.rho[b]) * (e[p_.species[a]] + e[p_.species[b]]) * F;
      E.k[q] = c * inv_m;
      d += E.k[q];
    }
    dmax = std::max(dmax, d);
  }
  const long m = std::max(1L, static_cast<long>(std::ceil(dt * dmax)));
  const double tau = dt / static_cast<double>(m);
  // start from the velocities that every other term gives at the end of the interval,
  // v + dt a (walls: their mirrored velocity, held), so that the step is the product of the
  // explicit update and the excess operator's (each stable alone) rather than their sum (which
  // is stable only to half the explicit limit: ViscousSubsteps.StableWhereTheExplicitStepIsNot)
  E.u.resize(3 * n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const double f = p_.is_wall(i) ? 0.0 : dt;
    E.u[3 * i] = p_.vx[i] + f * p_.ax[i];
    E.u[3 * i + 1] = p_.vy[i] + f * p_.ay[i];
    E.u[3 * i + 2] = p_.vz[i] + f * p_.az[i];
  }
  E.next.resize(3 * nr);
  std::vector<double>& u0 = E.start;
  u0.resize(3 * nr);
  for (size_t r = 0; r < nr; ++r) std::memcpy(u0.data() + 3 * r, E.u.data() + 3 * E.rows[r], 3 * sizeof(double));
  double* __restrict u = E.u.data();
  double* __restrict nx = E.next.data();
#pragma omp parallel
  for (long s = 0; s < m; ++s) {
#pragma omp for schedule(static)
    for (size_t r = 0; r < nr; ++r) {
      const size_t i = E.rows[r];
      double sx = 0, sy = 0, sz = 0;
      for (std::uint64_t q = E.off[r]; q < E.off[r + 1]; ++q) {
        const size_t j = E.col[q];
        sx += E.k[q] * (u[3 * j] - u[3 * i]);
        sy += E.k[q] * (u[3 * j + 1] - u[3 * i + 1]);
        sz += E.k[q] * (u[3 * j + 2] - u[3 * i + 2]);
      }
      nx[3 * r] = u[3 * i] + tau * sx;
      nx[3 * r + 1] = u[3 * i + 1] + tau * sy;
      nx[3 * r + 2] = u[3 * i + 2] + tau * sz;
    }
#pragma omp for schedule(static)
    for (size_t r = 0; r < nr; ++r) std::memcpy(u + 3 * E.rows[r], nx + 3 * r, 3 * sizeof(double));
  }
  const double inv_dt = 1.0 / dt;
#pragma omp parallel for schedule(static)
  for (size_t r = 0; r < nr; ++r) {
    const size_t i = E.rows[r];
    p_.ax[i] += (u[3 * i] - u0[3 * r]) * inv_dt;
    p_.ay[i] += (u[3 * i + 1] - u0[3 * r + 1]) * inv_dt;
    p_.az[i] += (u[3 * i + 2] - u0[3 * r + 2]) * inv_dt;
  }
  substeps += m;
  ++substep_steps;
}

}  // namespace rbc::flow
