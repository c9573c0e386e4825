#include "sph_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <omp.h>

namespace rbc::flow {

using sph::Species;

SphSolver::SphSolver(sph::ParticleSet& p, const sph::Box& box, const SphParams& prm)
    : p_(p), box_(box), prm_(prm), kernel_(prm.kernel, prm.h), list_(2.0 * prm.h, prm.skin * prm.h) {}

void SphSolver::initialize(bool from_reference) {
  present_.fill(false);
  for (auto s : p_.species) present_[s] = true;
  if (from_reference) {
    // A checkpointed state: lists from the stored reference positions, no re-sort, and the
    // stored accelerations (they were computed from the half-step velocities and densities,
    // which the state no longer holds): the continuation is that of the uninterrupted run.
    query_.assign(p_.size(), 1);
    list_.build(box_, p_.reference_positions(), query_, p_.species_is_wall(), true);
    list_.partition(p_.species_is_wall());
  } else {
    rebuild(true);
    compute_forces();
  }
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
  list_.build(box_, p_.positions(), query_, p_.species_is_wall(), true);
  list_.partition(p_.species_is_wall());
  ++rebuilds;  // counts the builds of the run (restored from a checkpoint)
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
  const bool wendland = prm_.kernel == sph::KernelType::wendland_c2;
  const double inv_h = 1.0 / prm_.h, w0 = kernel_.W(0.0);
  double L[3], hL[3];
  for (int a = 0; a < 3; ++a) {
    L[a] = box_.periodic[a] ? box_.length(a) : 0.0;
    hL[a] = box_.periodic[a] ? 0.5 * box_.length(a) : 1e300;
  }
#pragma omp parallel for schedule(dynamic, 512)
  for (size_t w = 0; w < n; ++w) {
    if (!p_.is_wall(w)) continue;
    double sw = 0, sp = 0, srho0 = 0, svx = 0, svy = 0, svz = 0;
    for (std::uint32_t f : list_.of(w)) {  // wall lists hold fluid particles only
      double dx = p_.x[w] - p_.x[f], dy = p_.y[w] - p_.y[f], dz = p_.z[w] - p_.z[f];
      dx -= (dx > hL[0]) * L[0] - (dx < -hL[0]) * L[0];
      dy -= (dy > hL[1]) * L[1] - (dy < -hL[1]) * L[1];
      dz -= (dz > hL[2]) * L[2] - (dz < -hL[2]) * L[2];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      double W;
      if (wendland) {  // branch-free Wendland C2, 0 beyond the support
        const double q = r * inv_h, t = std::max(0.0, 1.0 - 0.5 * q), t2 = t * t;
        W = w0 * t2 * t2 * (2.0 * q + 1.0);
      } else {
        W = kernel_.W(r);
      }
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

template <class T>
void SphSolver::pack() {
  const size_t n = p_.size();
  auto& pk = packed<T>();
  pk.resize(n);
  const double mu_wall = prm_.species[static_cast<int>(Species::plasma)].mu;
  const double x0 = box_.lo[0], y0 = box_.lo[1], z0 = box_.lo[2];
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const bool wall = p_.is_wall(i);
    const auto& sp = prm_.species[p_.species[i]];
    Packed<T>& q = pk[i];
    q.x = static_cast<T>(p_.x[i] - x0);
    q.y = static_cast<T>(p_.y[i] - y0);
    q.z = static_cast<T>(p_.z[i] - z0);
    q.vx = static_cast<T>(p_.vx[i]);
    q.vy = static_cast<T>(p_.vy[i]);
    q.vz = static_cast<T>(p_.vz[i]);
    q.cvx = static_cast<T>(wall ? p_.wvx[i] : p_.vx[i]);
    q.cvy = static_cast<T>(wall ? p_.wvy[i] : p_.vy[i]);
    q.cvz = static_cast<T>(wall ? p_.wvz[i] : p_.vz[i]);
    q.pr2 = static_cast<T>(p_.p[i] / (p_.rho[i] * p_.rho[i]));
    q.V = static_cast<T>(p_.m[i] / p_.rho[i]);
    q.mu = static_cast<T>(wall ? mu_wall : sp.mu);
    q.dev = static_cast<T>(wall ? 0.0 : p_.rho[i] - sp.rho0);
    q.m = static_cast<T>(p_.m[i]);
    q.rho = static_cast<T>(p_.rho[i]);
    q.inv_rho = static_cast<T>(1.0 / p_.rho[i]);
    q.pad[0] = q.pad[1] = 0;
  }
}

namespace {

// W'(r)/r of the Wendland C2 kernel, branch-free (0 outside the support) for the pair loop.
template <class T>
struct WendlandGrad {
  T inv_h, c;
  explicit WendlandGrad(const sph::Kernel& k) : inv_h(T(1.0 / k.h())), c(T(k.grad_factor(0.0))) {}
  T operator()(T r2) const {
    const T t = std::max(T(0), T(1) - T(0.5) * std::sqrt(r2) * inv_h);
    return c * t * t * t;
  }
};

template <class T>
struct GenericGrad {
  const sph::Kernel* k;
  T operator()(T r2) const { return static_cast<T>(k->grad_factor(std::sqrt(double(r2)))); }
};

}  // namespace

// Pair loop over half lists: each fluid-fluid pair is computed once and applied to both
// particles (antisymmetric momentum exchange, so momentum is conserved to round-off); each
// fluid-wall pair is one-sided. Every thread accumulates into its own arrays, summed in thread
// order afterwards: with a static schedule the result is reproducible for a given thread
// count (and bit-for-bit between runs on one thread).
// The periodic axes are template parameters: the minimum-image correction costs nothing on
// the other axes.
template <class T, class Grad, bool PX, bool PY, bool PZ>
void SphSolver::fluid_rates_with(const Grad& grad) {
  const size_t n = p_.size();
  const T diff = static_cast<T>(prm_.delta * prm_.h * prm_.c * 2.0);
  T L[3], hL[3];
  for (int a = 0; a < 3; ++a) {
    L[a] = box_.periodic[a] ? static_cast<T>(box_.length(a)) : T(0);
    hL[a] = box_.periodic[a] ? static_cast<T>(0.5 * box_.length(a)) : std::numeric_limits<T>::max();
  }
  const Packed<T>* __restrict pk = packed<T>().data();
  auto& accs = accumulators<T>();
  const int nt = omp_get_max_threads();
  accs.resize(static_cast<size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    auto& acc = accs[static_cast<size_t>(omp_get_thread_num())];
    acc.assign(4 * n, T(0));  // interleaved (ax, ay, az, drho) per particle
    T* __restrict A = acc.data();
    std::vector<T> R;  // reactions of one particle's fluid pairs
#pragma omp for schedule(static, 1024)
    for (size_t i = 0; i < n; ++i) {
      if (p_.is_wall(i)) continue;
      // particle i's fields as locals: the compiler cannot prove that the scattered reactions
      // do not overwrite them, and reloading them every pair stops the vectoriser
      const Packed<T> a = pk[i];
      const T rhoi = a.rho, inv_rhoi = a.inv_rho;
      T ax = 0, ay = 0, az = 0, dr = 0;
      const auto nb = list_.of(i);
      const std::uint32_t* J = nb.data();
      const int cnt = static_cast<int>(nb.size());
      const int nf = static_cast<int>(list_.split(i));  // fluid partners first, then walls
      // Fluid partners, in two passes: the pair terms in a loop the compiler vectorises (it
      // does not vectorise an indexed read-modify-write), the reactions stored in a contiguous
      // per-thread buffer; then the reactions scattered to the partners.
      if (static_cast<int>(R.size()) < 4 * nf) R.resize(4 * static_cast<size_t>(nf));
      T* __restrict Rx = R.data();
      T* __restrict Ry = Rx + nf;
      T* __restrict Rz = Ry + nf;
      T* __restrict Rd = Rz + nf;
#pragma omp simd reduction(+ : ax, ay, az, dr)
      for (int k = 0; k < nf; ++k) {
        const Packed<T>& b = pk[J[k]];
        T dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
        if constexpr (PX) dx -= (dx > hL[0]) * L[0] - (dx < -hL[0]) * L[0];
        if constexpr (PY) dy -= (dy > hL[1]) * L[1] - (dy < -hL[1]) * L[1];
        if constexpr (PZ) dz -= (dz > hL[2]) * L[2] - (dz < -hL[2]) * L[2];
        const T r2 = dx * dx + dy * dy + dz * dz;
        const T F = grad(r2);  // grad_i W = (dx, dy, dz) F; 0 beyond the support
        // (no early exit beyond the support: a branch costs more than the arithmetic)
        const T fp = -(a.pr2 + b.pr2) * F;  // pressure, times m_j (on i) or m_i (on j)
        // Morris viscosity: (mu_i + mu_j) (r . grad W) m_j / (rho_i rho_j r^2) = V_j (mu_i + mu_j) F / rho_i;
        // finite at r -> 0, so no regularising eta^2 is needed (0.01 h^2 biases it by ~1%).
        const T fv = (a.mu + b.mu) * F;
        const T vx = a.vx - b.vx, vy = a.vy - b.vy, vz = a.vz - b.vz;
        const T cont = F * (vx * dx + vy * dy + vz * dz);
        const T ddev = diff * (b.dev - a.dev) * F;
        const T Vj = b.m * b.inv_rho, vi = Vj * inv_rhoi, vj = a.V * b.inv_rho;
        ax += b.m * fp * dx + vi * fv * vx;
        ay += b.m * fp * dy + vi * fv * vy;
        az += b.m * fp * dz + vi * fv * vz;
        dr += Vj * (rhoi * cont - ddev);
        Rx[k] = a.m * fp * dx + vj * fv * vx;
        Ry[k] = a.m * fp * dy + vj * fv * vy;
        Rz[k] = a.m * fp * dz + vj * fv * vz;
        Rd[k] = a.V * (b.rho * cont + ddev);
      }
      for (int k = 0; k < nf; ++k) {
        T* Aj = A + 4 * static_cast<size_t>(J[k]);
        Aj[0] -= Rx[k];
        Aj[1] -= Ry[k];
        Aj[2] -= Rz[k];
        Aj[3] += Rd[k];
      }
      // Wall partners (one-sided): mirrored velocity for viscosity, the wall's own for
      // continuity, no density diffusion.
#pragma omp simd reduction(+ : ax, ay, az, dr)
      for (int k = nf; k < cnt; ++k) {
        const Packed<T>& b = pk[J[k]];
        T dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
        if constexpr (PX) dx -= (dx > hL[0]) * L[0] - (dx < -hL[0]) * L[0];
        if constexpr (PY) dy -= (dy > hL[1]) * L[1] - (dy < -hL[1]) * L[1];
        if constexpr (PZ) dz -= (dz > hL[2]) * L[2] - (dz < -hL[2]) * L[2];
        const T F = grad(dx * dx + dy * dy + dz * dz);
        const T fp = -(a.pr2 + b.pr2) * F;
        const T fv = (a.mu + b.mu) * F;
        const T vx = a.vx - b.vx, vy = a.vy - b.vy, vz = a.vz - b.vz;
        const T cont = F * ((a.vx - b.cvx) * dx + (a.vy - b.cvy) * dy + (a.vz - b.cvz) * dz);
        const T vi = b.V * inv_rhoi;
        ax += b.m * fp * dx + vi * fv * vx;
        ay += b.m * fp * dy + vi * fv * vy;
        az += b.m * fp * dz + vi * fv * vz;
        dr += b.V * rhoi * cont;
      }
      T* Ai = A + 4 * i;
      Ai[0] += ax;
      Ai[1] += ay;
      Ai[2] += az;
      Ai[3] += dr;
    }
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (p_.is_wall(i)) continue;
      double ax = 0, ay = 0, az = 0, dr = 0;
      for (int t = 0; t < nt; ++t) {
        const T* At = accs[static_cast<size_t>(t)].data() + 4 * i;
        ax += At[0];
        ay += At[1];
        az += At[2];
        dr += At[3];
      }
      const auto& si = prm_.species[p_.species[i]];
      const double inv_m = 1.0 / p_.m[i];
      p_.ax[i] = ax + si.g[0] + p_.fx[i] * inv_m;
      p_.ay[i] = ay + si.g[1] + p_.fy[i] * inv_m;
      p_.az[i] = az + si.g[2] + p_.fz[i] * inv_m;
      p_.drho[i] = dr;
    }
  }
}

template <class T, class Grad>
void SphSolver::fluid_rates_dispatch(const Grad& g) {
  const auto& P = box_.periodic;
  const int mask = P[0] | (P[1] << 1) | (P[2] << 2);
  switch (mask) {
    case 0: return fluid_rates_with<T, Grad, false, false, false>(g);
    case 1: return fluid_rates_with<T, Grad, true, false, false>(g);
    case 5: return fluid_rates_with<T, Grad, true, false, true>(g);
    case 7: return fluid_rates_with<T, Grad, true, true, true>(g);
    default: return fluid_rates_with<T, Grad, true, true, true>(g);  // correct for any mask
  }
}

void SphSolver::fluid_rates() {
  const bool wendland = prm_.kernel == sph::KernelType::wendland_c2;
  if (prm_.mixed_precision) {
    pack<float>();
    if (wendland) fluid_rates_dispatch<float>(WendlandGrad<float>(kernel_));
    else fluid_rates_dispatch<float>(GenericGrad<float>{&kernel_});
  } else {
    pack<double>();
    if (wendland) fluid_rates_dispatch<double>(WendlandGrad<double>(kernel_));
    else fluid_rates_dispatch<double>(GenericGrad<double>{&kernel_});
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
