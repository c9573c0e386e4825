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
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>

#include <omp.h>

#include "sph_solver.hpp"

namespace rbc::flow {

double SphSolver::mu_explicit_of(int k) const { return explicit_viscosity(prm_.species[k].mu, prm_.mu_explicit); }

// each species' excess viscosity e (walls: 0; the pair loop gives them the plasma's)
std::array<double, sph::kNumSpecies> SphSolver::excess_table() const {
  std::array<double, sph::kNumSpecies> e{};
  for (int k = 0; k < sph::kNumSpecies; ++k) e[k] = k == static_cast<int>(sph::Species::wall) ? 0.0 : mu_excess_of(k);
  return e;
}

void SphSolver::build_excess_operator() {  // (its time is the list build's: rebuild_seconds)
  auto& E = excess_;
  E.active = false;
  E.a.clear();
  E.b.clear();
  E.rows.clear();
  E.off.assign(1, 0);
  E.col.clear();
  E.pair.clear();
  const auto e = excess_table();
  bool any = false;
  for (int k = 0; k < sph::kNumSpecies; ++k) any = any || (present_[k] && e[k] > 0);
  if (!any) return;
  E.active = true;
  const size_t n = p_.size();
  const auto ex = [&](size_t i) { return e[p_.species[i]]; };
  // the pairs, from the half lists in one pass: fluid pairs, then (appended) wall pairs
  std::vector<std::uint32_t> wa, wb;
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    const auto nb = list_.of(i);
    const size_t nf = list_.split(i);
    const double ei = ex(i);
    for (size_t k = 0; k < nf; ++k)
      if (ei + ex(nb[k]) > 0) E.a.push_back(static_cast<std::uint32_t>(i)), E.b.push_back(nb[k]);
    if (ei > 0)
      for (size_t k = nf; k < nb.size(); ++k) wa.push_back(static_cast<std::uint32_t>(i)), wb.push_back(nb[k]);
  }
  E.fluid_pairs = E.a.size();
  E.a.insert(E.a.end(), wa.begin(), wa.end());
  E.b.insert(E.b.end(), wb.begin(), wb.end());
  E.esum.resize(E.a.size());  // e_i + e_j of each pair (species do not change between builds)
  for (size_t q = 0; q < E.a.size(); ++q) E.esum[q] = ex(E.a[q]) + ex(E.b[q]);
  // the rows: each fluid pair in both its particles' rows, a wall pair in its fluid particle's;
  // a row's fluid partners first (by their row index), then its walls (by particle index)
  std::vector<std::uint32_t> count(n, 0), walls(n, 0);
  for (size_t q = 0; q < E.a.size(); ++q) {
    ++count[E.a[q]];
    if (q < E.fluid_pairs) ++count[E.b[q]];
    else ++walls[E.a[q]];
  }
  std::vector<std::uint64_t> pos(n, 0), wpos(n, 0);
  std::vector<std::uint32_t> row_of(n, 0);
  E.wall_off.clear();
  for (size_t i = 0; i < n; ++i) {
    if (count[i] == 0) continue;
    row_of[i] = static_cast<std::uint32_t>(E.rows.size());
    pos[i] = E.off.back();
    wpos[i] = E.off.back() + count[i] - walls[i];
    E.wall_off.push_back(wpos[i]);
    E.rows.push_back(static_cast<std::uint32_t>(i));
    E.off.push_back(E.off.back() + count[i]);
  }
  E.col.resize(E.off.back());
  E.pair.resize(E.off.back());
  for (size_t q = 0; q < E.a.size(); ++q) {
    const std::uint32_t i = E.a[q], j = E.b[q];
    if (q < E.fluid_pairs) {
      E.col[pos[i]] = row_of[j];
      E.pair[pos[i]++] = static_cast<std::uint32_t>(q);
      E.col[pos[j]] = row_of[i];
      E.pair[pos[j]++] = static_cast<std::uint32_t>(q);
    } else {
      E.col[wpos[i]] = j;
      E.pair[wpos[i]++] = static_cast<std::uint32_t>(q);
    }
  }
  E.c.resize(E.a.size());
  E.k.resize(E.col.size());
  E.u.resize(3 * E.rows.size());
  E.start.resize(3 * E.rows.size());
  E.next.resize(3 * E.rows.size());
  E.wall_sum.resize(4 * E.rows.size());
}

void SphSolver::excess_viscosity(double dt) {
  auto& E = excess_;
  if (!E.active || E.rows.empty() || dt <= 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  const size_t nr = E.rows.size(), np = E.a.size();
  // the pairs' coefficients (double precision, one evaluation per pair: c_ij = c_ji)
  std::array<double, 3> L{}, inv_L{};
  for (int k = 0; k < 3; ++k)
    if (box_.periodic[k]) L[k] = box_.length(k), inv_L[k] = 1.0 / L[k];
  const bool wendland = prm_.kernel == sph::KernelType::wendland_c2;
  const double g0 = std::abs(kernel_.grad_factor(0.0)), inv_2h = 0.5 / prm_.h;
  const size_t n = p_.size();
  E.V.resize(n);
  double* __restrict V = E.V.data();
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) V[i] = p_.m[i] / p_.rho[i];
  const std::uint32_t* __restrict pa = E.a.data();
  const std::uint32_t* __restrict pb = E.b.data();
  const double* __restrict es = E.esum.data();
  const double *__restrict x = p_.x.data(), *__restrict y = p_.y.data(), *__restrict z = p_.z.data();
  double* __restrict c = E.c.data();
#pragma omp parallel for schedule(static)
  for (size_t q = 0; q < np; ++q) {
    const size_t i = pa[q], j = pb[q];
    double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    dx -= L[0] * std::nearbyint(dx * inv_L[0]);
    dy -= L[1] * std::nearbyint(dy * inv_L[1]);
    dz -= L[2] * std::nearbyint(dz * inv_L[2]);
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    double F;
    if (wendland) {
      const double t = std::max(0.0, 1.0 - r * inv_2h);
      F = g0 * t * t * t;
    } else {
      F = std::abs(kernel_.grad_factor(r));
    }
    c[q] = V[i] * V[j] * es[q] * F;
  }
  // the rows' k_ij = c_ij / m_i in row order, their sums d_i (which set the number of
  // sub-steps), and the held walls' part: sum_w k_iw v_w and sum_w k_iw
  double* __restrict kq = E.k.data();
  double* __restrict ws = E.wall_sum.data();
  double dmax = 0;
#pragma omp parallel for schedule(static) reduction(max : dmax)
  for (size_t r = 0; r < nr; ++r) {
    const double inv_m = 1.0 / p_.m[E.rows[r]];
    double d = 0, wx = 0, wy = 0, wz = 0, wd = 0;
    for (std::uint64_t q = E.off[r]; q < E.off[r + 1]; ++q) {
      kq[q] = c[E.pair[q]] * inv_m;
      d += kq[q];
    }
    for (std::uint64_t q = E.wall_off[r]; q < E.off[r + 1]; ++q) {
      const size_t w = E.col[q];
      wx += kq[q] * p_.vx[w];
      wy += kq[q] * p_.vy[w];
      wz += kq[q] * p_.vz[w];
      wd += kq[q];
    }
    ws[4 * r] = wx, ws[4 * r + 1] = wy, ws[4 * r + 2] = wz, ws[4 * r + 3] = wd;
    dmax = std::max(dmax, d);
  }
  const long m = std::max(1L, static_cast<long>(std::ceil(dt * dmax)));
  const double tau = dt / static_cast<double>(m);
  // start from the velocities that every other term gives at the end of the interval,
  // v + dt a (walls: their mirrored velocity, held), so that the step is the product of the
  // explicit update and the excess operator's (each stable alone) rather than their sum (which
  // is stable only to half the explicit limit: ViscousSubsteps.StableWhereTheExplicitStepIsNot)
  double* __restrict u = E.u.data();
  double* __restrict u0 = E.start.data();
  double* __restrict nx = E.next.data();
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (size_t r = 0; r < nr; ++r) {
      const size_t i = E.rows[r];
      u0[3 * r] = u[3 * r] = p_.vx[i] + dt * p_.ax[i];
      u0[3 * r + 1] = u[3 * r + 1] = p_.vy[i] + dt * p_.ay[i];
      u0[3 * r + 2] = u[3 * r + 2] = p_.vz[i] + dt * p_.az[i];
    }
    for (long s = 0; s < m; ++s) {
#pragma omp for schedule(static)
      for (size_t r = 0; r < nr; ++r) {
        const double uix = u[3 * r], uiy = u[3 * r + 1], uiz = u[3 * r + 2];
        double sx = ws[4 * r] - ws[4 * r + 3] * uix, sy = ws[4 * r + 1] - ws[4 * r + 3] * uiy,
               sz = ws[4 * r + 2] - ws[4 * r + 3] * uiz;
        for (std::uint64_t q = E.off[r]; q < E.wall_off[r]; ++q) {
          const size_t j = E.col[q];
          sx += kq[q] * (u[3 * j] - uix);
          sy += kq[q] * (u[3 * j + 1] - uiy);
          sz += kq[q] * (u[3 * j + 2] - uiz);
        }
        nx[3 * r] = uix + tau * sx;
        nx[3 * r + 1] = uiy + tau * sy;
        nx[3 * r + 2] = uiz + tau * sz;
      }
#pragma omp for schedule(static)
      for (size_t r = 0; r < 3 * nr; ++r) u[r] = nx[r];
    }
    const double inv_dt = 1.0 / dt;
#pragma omp for schedule(static)
    for (size_t r = 0; r < nr; ++r) {
      const size_t i = E.rows[r];
      p_.ax[i] += (u[3 * r] - u0[3 * r]) * inv_dt;
      p_.ay[i] += (u[3 * r + 1] - u0[3 * r + 1]) * inv_dt;
      p_.az[i] += (u[3 * r + 2] - u0[3 * r + 2]) * inv_dt;
    }
  }
  substeps += m;
  ++substep_steps;
  substep_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace rbc::flow
