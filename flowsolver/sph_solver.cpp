#include "sph_solver.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rbc::flow {

using sph::Species;

SphSolver::SphSolver(sph::ParticleSet& p, const sph::Box& box, const SphParams& prm)
    : p_(p), box_(box), prm_(prm), kernel_(prm.kernel, prm.h), list_(2.0 * prm.h, prm.skin * prm.h) {}

void SphSolver::initialize(bool from_reference) {
  present_.fill(false);
  for (auto s : p_.species) present_[s] = true;
  if (from_reference) {
    // lists from the stored reference positions, no re-sort: identical to the original run
    query_.assign(p_.size(), 1);
    list_.build(box_, p_.reference_positions(), query_);
    ++rebuilds;
  } else {
    rebuild(true);
  }
  compute_forces();
  dt_ = choose_dt();
}

void SphSolver::rebuild(bool sort) {
  if (sort) {
    sph::CellGrid grid(box_, list_.radius() + list_.skin(), p_.positions());
    const auto& order = grid.order();
    bool identity = true;
    for (size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == k;
    if (!identity) {
      p_.permute(order);
      if (on_reorder) on_reorder(order);
    }
  }
  p_.x0 = p_.x;
  p_.y0 = p_.y;
  p_.z0 = p_.z;
  query_.assign(p_.size(), 1);
  list_.build(box_, p_.positions(), query_);
  ++rebuilds;
}

double SphSolver::step() {
  const double dt = dt_;
  const size_t n = p_.size();
  // kick (half) + drift
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) {
      p_.x[i] = box_.wrap_position(0, p_.x[i] + dt * p_.wvx[i]);
      p_.y[i] = box_.wrap_position(1, p_.y[i] + dt * p_.wvy[i]);
      p_.z[i] = box_.wrap_position(2, p_.z[i] + dt * p_.wvz[i]);
      continue;
    }
    p_.vx[i] += 0.5 * dt * p_.ax[i];
    p_.vy[i] += 0.5 * dt * p_.ay[i];
    p_.vz[i] += 0.5 * dt * p_.az[i];
    p_.rho[i] += 0.5 * dt * p_.drho[i];
    p_.x[i] = box_.wrap_position(0, p_.x[i] + dt * p_.vx[i]);
    p_.y[i] = box_.wrap_position(1, p_.y[i] + dt * p_.vy[i]);
    p_.z[i] = box_.wrap_position(2, p_.z[i] + dt * p_.vz[i]);
  }
  if (sph::max_displacement(box_, p_.positions(), p_.reference_positions()) > 0.5 * list_.skin()) rebuild(true);
  compute_forces();
  // kick (half)
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    p_.vx[i] += 0.5 * dt * p_.ax[i];
    p_.vy[i] += 0.5 * dt * p_.ay[i];
    p_.vz[i] += 0.5 * dt * p_.az[i];
    p_.rho[i] += 0.5 * dt * p_.drho[i];
  }
  time += dt;
  ++steps;
  dt_ = choose_dt();
  return dt;
}

void SphSolver::compute_forces() {
  if (external_forces) external_forces(p_);
  const size_t n = p_.size();
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i)
    if (!p_.is_wall(i)) p_.p[i] = pressure_of(p_.rho[i], p_.species[i]);
  wall_boundary();
  fluid_rates();
}

// Adami, Hu & Adams (2012): wall pressure from the fluid around it (with the body force's
// hydrostatic part), wall density from the equation of state, and the velocity mirrored so
// that the no-slip condition holds on the wall for the viscous term.
void SphSolver::wall_boundary() {
  const size_t n = p_.size();
  const double c2 = prm_.c * prm_.c;
  const double h2 = (2 * prm_.h) * (2 * prm_.h);
#pragma omp parallel for schedule(dynamic, 512)
  for (size_t w = 0; w < n; ++w) {
    if (!p_.is_wall(w)) continue;
    double sw = 0, sp = 0, srho0 = 0, svx = 0, svy = 0, svz = 0;
    for (std::uint32_t f : list_.of(w)) {
      if (p_.is_wall(f)) continue;
      const double dx = box_.wrap_delta(0, p_.x[w] - p_.x[f]);
      const double dy = box_.wrap_delta(1, p_.y[w] - p_.y[f]);
      const double dz = box_.wrap_delta(2, p_.z[w] - p_.z[f]);
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= h2) continue;
      const double W = kernel_.W(std::sqrt(r2));
      const auto& sp_f = prm_.species[p_.species[f]];
      // walls do not accelerate (fixed or moving at constant velocity)
      const double gdotr = sp_f.g[0] * dx + sp_f.g[1] * dy + sp_f.g[2] * dz;
      sw += W;
      sp += (p_.p[f] + p_.rho[f] * gdotr) * W;
      srho0 += sp_f.rho0 * W;
      svx += p_.vx[f] * W;
      svy += p_.vy[f] * W;
      svz += p_.vz[f] * W;
    }
    if (sw > 0) {
      p_.p[w] = sp / sw;
      const double rho0 = srho0 / sw;
      p_.rho[w] = rho0 + (p_.p[w] - prm_.p_background) / c2;
      p_.vx[w] = 2 * p_.wvx[w] - svx / sw;
      p_.vy[w] = 2 * p_.wvy[w] - svy / sw;
      p_.vz[w] = 2 * p_.wvz[w] - svz / sw;
    } else {
      p_.p[w] = prm_.p_background;
      p_.rho[w] = prm_.species[static_cast<int>(Species::plasma)].rho0;
      p_.vx[w] = p_.wvx[w];
      p_.vy[w] = p_.wvy[w];
      p_.vz[w] = p_.wvz[w];
    }
  }
}

void SphSolver::fluid_rates() {
  const size_t n = p_.size();
  const double h2 = (2 * prm_.h) * (2 * prm_.h);
  const double eta2 = 1e-4 * prm_.h * prm_.h;  // guards r -> 0 only: 0.01 h^2 biases the viscosity by ~1%
  const double diff = prm_.delta * prm_.h * prm_.c * 2.0;
#pragma omp parallel for schedule(dynamic, 512)
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    const auto& si = prm_.species[p_.species[i]];
    const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i];
    const double vxi = p_.vx[i], vyi = p_.vy[i], vzi = p_.vz[i];
    const double rhoi = p_.rho[i], pi_r2 = p_.p[i] / (rhoi * rhoi), mui = si.mu;
    const double dev_i = rhoi - si.rho0;
    double ax = 0, ay = 0, az = 0, drho = 0;
    for (std::uint32_t j : list_.of(i)) {
      const double dx = box_.wrap_delta(0, xi - p_.x[j]);
      const double dy = box_.wrap_delta(1, yi - p_.y[j]);
      const double dz = box_.wrap_delta(2, zi - p_.z[j]);
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= h2) continue;
      const double F = kernel_.grad_factor(std::sqrt(r2));  // grad_i W = (dx, dy, dz) F
      const bool wall = p_.is_wall(j);
      const double rhoj = p_.rho[j], mj = p_.m[j];
      const double muj = wall ? mui : prm_.species[p_.species[j]].mu;
      // pressure
      const double pres = -mj * (pi_r2 + p_.p[j] / (rhoj * rhoj)) * F;
      // viscosity (Morris): v_ij with the wall's mirrored velocity
      const double visc = mj * (mui + muj) * F * r2 / (rhoi * rhoj * (r2 + eta2));
      const double vxij = vxi - p_.vx[j], vyij = vyi - p_.vy[j], vzij = vzi - p_.vz[j];
      ax += pres * dx + visc * vxij;
      ay += pres * dy + visc * vyij;
      az += pres * dz + visc * vzij;
      // continuity with the wall's own (prescribed) velocity
      const double cvx = wall ? vxi - p_.wvx[j] : vxij;
      const double cvy = wall ? vyi - p_.wvy[j] : vyij;
      const double cvz = wall ? vzi - p_.wvz[j] : vzij;
      const double Vj = mj / rhoj;
      drho += rhoi * Vj * F * (cvx * dx + cvy * dy + cvz * dz);
      // density diffusion of the deviation from each species' rest density
      if (diff > 0 && !wall) {
        const double dev_j = rhoj - prm_.species[p_.species[j]].rho0;
        drho -= diff * Vj * (dev_j - dev_i) * F;
      }
    }
    const double inv_m = 1.0 / p_.m[i];
    p_.ax[i] = ax + si.g[0] + p_.fx[i] * inv_m;
    p_.ay[i] = ay + si.g[1] + p_.fy[i] * inv_m;
    p_.az[i] = az + si.g[2] + p_.fz[i] * inv_m;
    p_.drho[i] = drho;
  }
}

double SphSolver::choose_dt() {
  const size_t n = p_.size();
  double v2 = 0, a2 = 0, derr = 0;
  bool finite = true;
#pragma omp parallel for reduction(max : v2, a2, derr) reduction(&& : finite)
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    const double vv = p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i];
    const double aa = p_.ax[i] * p_.ax[i] + p_.ay[i] * p_.ay[i] + p_.az[i] * p_.az[i];
    const double rho0 = prm_.species[p_.species[i]].rho0;
    finite = finite && std::isfinite(vv) && std::isfinite(aa) && std::isfinite(p_.rho[i]);
    v2 = std::max(v2, vv);
    a2 = std::max(a2, aa);
    derr = std::max(derr, std::abs(p_.rho[i] / rho0 - 1.0));
  }
  stats_ = {std::sqrt(v2), std::sqrt(a2), derr, finite};
  double nu_max = 0;
  for (int k = 0; k < sph::kNumSpecies; ++k)
    if (present_[k]) nu_max = std::max(nu_max, prm_.species[k].mu / prm_.species[k].rho0);
  double dt = prm_.cfl * prm_.h / (prm_.c + stats_.max_speed);
  dt = std::min(dt, prm_.visc * prm_.h * prm_.h / nu_max);
  if (stats_.max_accel > 0) dt = std::min(dt, prm_.force * std::sqrt(prm_.h / stats_.max_accel));
  return dt;
}

}  // namespace rbc::flow
