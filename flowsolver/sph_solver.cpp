#include "sph_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <numeric>

#include <omp.h>

#include <Eigen/Eigenvalues>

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
    list_.build(box_, p_.reference_positions(), query_, p_.species_is_wall(), true);  // fluid partners, then walls
    pad_lists();
    build_excess_operator();
    if (on_lists) on_lists();
  } else {
    rebuild(true);
    compute_forces();
    if (excess_.active) {
      // the first step's first kick takes these accelerations: the excess viscosity's over the
      // step that the others give
      excess_viscosity(choose_dt());
    }
  }
  dt_ = choose_dt();
}

void SphSolver::rebuild(bool sort) {
  const auto t0 = std::chrono::steady_clock::now();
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
  list_.build(box_, p_.positions(), query_, p_.species_is_wall(), true);  // fluid partners, then walls
  pad_lists();
  build_excess_operator();
  if (on_lists) on_lists();
  ++rebuilds;  // counts the builds of the run (restored from a checkpoint)
  rebuild_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  excess_viscosity(dt);  // sph.viscosity_substeps (viscous_substeps.cpp)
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

namespace {

// The Wendland C2 kernel for the pair loops, branch-free (0 outside the support): W and
// W'(r)/r as functions of r^2.
template <class T>
struct WendlandKern {
  T inv_h, c, w0;
  explicit WendlandKern(const sph::Kernel& k)
      : inv_h(T(1.0 / k.h())), c(T(k.grad_factor(0.0))), w0(T(k.W(0.0))) {}
  T grad(T r2) const { return grad_r(std::sqrt(r2)); }
  T grad_r(T r) const {  // the same from r
    const T t = std::max(T(0), T(1) - T(0.5) * r * inv_h);
    return c * t * t * t;
  }
  T W(T r2) const {
    const T q = std::sqrt(r2) * inv_h, t = std::max(T(0), T(1) - T(0.5) * q), t2 = t * t;
    return w0 * t2 * t2 * (T(2) * q + T(1));
  }
};

template <class T>
struct GenericKern {
  const sph::Kernel* k;
  T grad(T r2) const { return static_cast<T>(k->grad_factor(std::sqrt(double(r2)))); }
  T grad_r(T r) const { return static_cast<T>(k->grad_factor(double(r))); }
  T W(T r2) const { return static_cast<T>(k->W(std::sqrt(double(r2)))); }
};

// Minimum image along a periodic axis (P), branch-free.
template <bool P, class T>
inline T wrap(T d, T L, T hL) {
  if constexpr (P) d -= (d > hL) * L - (d < -hL) * L;
  return d;
}

// a[0..3] -= b[0..3] as one short vector (GCC and Clang vector extension; a plain loop of
// four is left scalar by GCC 12)
template <class T>
inline void sub4(T* __restrict a, const T* __restrict b) {
  typedef T V4 __attribute__((vector_size(4 * sizeof(T))));
  V4 va, vb;
  std::memcpy(&va, a, sizeof va);
  std::memcpy(&vb, b, sizeof vb);
  va -= vb;
  std::memcpy(a, &va, sizeof va);
}

// The 8 x 8 transposition of r (r[k][f] -> r[f][k]) in three rounds of shuffles.
template <class V>
inline void transpose8(V* r) {
  V t[8], u[8];
  for (int k = 0; k < 8; k += 2) {
    t[k] = __builtin_shufflevector(r[k], r[k + 1], 0, 8, 2, 10, 4, 12, 6, 14);
    t[k + 1] = __builtin_shufflevector(r[k], r[k + 1], 1, 9, 3, 11, 5, 13, 7, 15);
  }
  for (int k = 0; k < 8; k += 4)
    for (int o = 0; o < 2; ++o) {
      u[k + o] = __builtin_shufflevector(t[k + o], t[k + o + 2], 0, 1, 8, 9, 4, 5, 12, 13);
      u[k + o + 2] = __builtin_shufflevector(t[k + o], t[k + o + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    }
  for (int o = 0; o < 4; ++o) {
    r[o] = __builtin_shufflevector(u[o], u[o + 4], 0, 1, 2, 3, 8, 9, 10, 11);
    r[o + 4] = __builtin_shufflevector(u[o], u[o + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
}

// The field columns of partner records copied by gather_columns (fields in record order).
template <class T>
struct Columns {
  const T *x, *y, *z, *vx, *vy, *vz, *cvx, *cvy, *cvz, *pr2, *Vg, *mu, *dev, *m, *rho, *inv_rho;
  Columns(const T* b, int cnt)
      : x(b), y(b + cnt), z(b + 2 * cnt), vx(b + 3 * cnt), vy(b + 4 * cnt), vz(b + 5 * cnt), cvx(b + 6 * cnt),
        cvy(b + 7 * cnt), cvz(b + 8 * cnt), pr2(b + 9 * cnt), Vg(b + 10 * cnt), mu(b + 11 * cnt), dev(b + 12 * cnt),
        m(b + 13 * cnt), rho(b + 14 * cnt), inv_rho(b + 15 * cnt) {}
};

}  // namespace

// Copies the records of the partners J[0, cnt) (cnt a whole number of blocks) field by field:
// out[f * cnt + k] is field f of partner k. Whole records are loaded as vectors and transposed
// in registers, so the vectorised pair loops that follow read their partners' fields with
// contiguous loads (the compiler would otherwise assemble every field of every partner from
// one scalar load each).
template <class T>
void SphSolver::gather_columns(const Packed<T>* __restrict pk, const std::uint32_t* __restrict J, int cnt,
                               T* __restrict out) {
  using P = Packed<T>;
  static_assert(sizeof(P) == 2 * kBlock * sizeof(T));
  // the field order Columns assumes
  static_assert(offsetof(P, x) == 0 && offsetof(P, y) == sizeof(T) && offsetof(P, z) == 2 * sizeof(T) &&
                offsetof(P, vx) == 3 * sizeof(T) && offsetof(P, vy) == 4 * sizeof(T) &&
                offsetof(P, vz) == 5 * sizeof(T) && offsetof(P, cvx) == 6 * sizeof(T) &&
                offsetof(P, cvy) == 7 * sizeof(T) && offsetof(P, cvz) == 8 * sizeof(T) &&
                offsetof(P, pr2) == 9 * sizeof(T) && offsetof(P, Vg) == 10 * sizeof(T) &&
                offsetof(P, mu) == 11 * sizeof(T) && offsetof(P, dev) == 12 * sizeof(T) &&
                offsetof(P, m) == 13 * sizeof(T) && offsetof(P, rho) == 14 * sizeof(T) &&
                offsetof(P, inv_rho) == 15 * sizeof(T));
  typedef T V __attribute__((vector_size(kBlock * sizeof(T))));
  for (int k = 0; k < cnt; k += kBlock)
    for (int half = 0; half < 2; ++half) {
      V r[kBlock];
      for (int l = 0; l < kBlock; ++l)
        std::memcpy(&r[l], reinterpret_cast<const char*>(pk + J[k + l]) + half * sizeof(V), sizeof(V));
      transpose8(r);
      for (int f = 0; f < kBlock; ++f) std::memcpy(out + (half * kBlock + f) * cnt + k, &r[f], sizeof(V));
    }
}

void SphSolver::compute_forces() {
  if (external_forces) external_forces(p_);
  const bool wendland = prm_.kernel == sph::KernelType::wendland_c2;
  if (prm_.mixed_precision) {
    if (wendland) interactions<float>(WendlandKern<float>(kernel_));
    else interactions<float>(GenericKern<float>{&kernel_});
  } else {
    if (wendland) interactions<double>(WendlandKern<double>(kernel_));
    else interactions<double>(GenericKern<double>{&kernel_});
  }
}

template <class T, class Kern>
void SphSolver::interactions(const Kern& kern) {
  const auto& P = box_.periodic;
  const int mask = P[0] | (P[1] << 1) | (P[2] << 2);
  switch (mask) {
    case 0: return interactions_with<T, Kern, false, false, false>(kern);
    case 1: return interactions_with<T, Kern, true, false, false>(kern);
    case 5: return interactions_with<T, Kern, true, false, true>(kern);
    case 7: return interactions_with<T, Kern, true, true, true>(kern);
    default: return interactions_with<T, Kern, true, true, true>(kern);  // correct for any mask
  }
}

// The pair interactions of one step: the fluid records first (pressures from the equation of
// state), then the wall particles' boundary values from them, then the wall records, then
// the pair loop.
template <class T, class Kern, bool PX, bool PY, bool PZ>
void SphSolver::interactions_with(const Kern& kern) {
  pack<T>(false);
  wall_boundary_with<T, Kern, PX, PY, PZ>(kern);
  pack<T>(true);
  if (prm_.diffusion_correction && prm_.delta > 0) density_gradients_with<T, Kern, PX, PY, PZ>(kern);
  else grad_.assign(4 * (p_.size() + 1), 0.0);
  if (present_[static_cast<int>(Species::membrane)] || present_[static_cast<int>(Species::cytoplasm)])
    fluid_rates_with<T, Kern, PX, PY, PZ, true>(kern);
  else
    fluid_rates_with<T, Kern, PX, PY, PZ, false>(kern);
}

// delta-SPH (Antuono, Colagrossi, Marrone & Molteni 2010; Antuono et al. 2012): the density
// gradient of each fluid particle over the partners its density diffusion acts with (fluid
// partners of its own group), renormalised so that it is exact for a linear density field on
// any support, also one cut off by a membrane or the plasma's edge:
//   G_i = M_i^+ sum_j V_j (rho_j - rho_i) F_ij d_ij,   M_i = -sum_j V_j F_ij d_ij d_ij^T,
// d_ij = r_i - r_j, grad_i W_ij = F_ij d_ij (F < 0), M = identity for a full support. M^+ is the
// pseudo-inverse over M's eigenvalues above 0.1 of its largest: a membrane's own partners lie
// in a sheet, and its gradient is the in-plane one; a particle with no partner gets G = 0 (the
// uncorrected term). The lists are half lists: a pair adds the same vector and tensor to both
// particles, weighted by V_j for i and V_i for j. Double accumulators summed in thread order
// (reproducible for a given thread count).
template <class T, class Kern, bool PX, bool PY, bool PZ>
void SphSolver::density_gradients_with(const Kern& kern) {
  const size_t n = p_.size();
  T L[3], hL[3];
  periods(L, hL);
  const Packed<T>* __restrict pk = packed<T>().data();
  const int nt = omp_get_max_threads();
  gacc_.resize(static_cast<size_t>(nt));
  grad_.assign(4 * (n + 1), 0.0);
#pragma omp parallel num_threads(nt)
  {
    auto& acc = gacc_[static_cast<size_t>(omp_get_thread_num())];
    acc.assign(9 * (n + 1), 0.0);  // per particle: sum V dd F d (3), then M (xx, yy, zz, xy, xz, yz)
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    const size_t lo = work_split(t, static_cast<size_t>(omp_get_num_threads()));
    const size_t hi = work_split(t + 1, static_cast<size_t>(omp_get_num_threads()));
    for (size_t i = lo; i < hi; ++i) {
      if (p_.is_wall(i)) continue;
      const Packed<T>& a = pk[i];
      const double Vi = double(a.m) * double(a.inv_rho);
      const std::uint32_t* J = pidx_.data() + poff_[i];
      const int nf = static_cast<int>(pnf_[i]);
      double* Ai = acc.data() + 9 * i;
      for (int k = 0; k < nf; ++k) {
        const std::uint32_t j = J[k];
        if (j >= n) continue;  // the ghost
        const Packed<T>& b = pk[j];
        if (b.Vg != a.Vg) continue;  // another group: no diffusion between them
        const double dx = wrap<PX>(a.x - b.x, L[0], hL[0]), dy = wrap<PY>(a.y - b.y, L[1], hL[1]),
                     dz = wrap<PZ>(a.z - b.z, L[2], hL[2]);
        const double F = kern.grad_r(static_cast<T>(std::sqrt(dx * dx + dy * dy + dz * dz)));
        if (F == 0) continue;
        const double dd = double(b.dev) - double(a.dev);
        const double v[9] = {dd * F * dx,  dd * F * dy,  dd * F * dz,  -F * dx * dx, -F * dy * dy,
                             -F * dz * dz, -F * dx * dy, -F * dx * dz, -F * dy * dz};
        const double Vj = double(b.m) * double(b.inv_rho);
        double* Aj = acc.data() + 9 * static_cast<size_t>(j);
        for (int c = 0; c < 9; ++c) {
          Ai[c] += Vj * v[c];
          Aj[c] += Vi * v[c];
        }
      }
    }
#pragma omp barrier
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (p_.is_wall(i)) continue;
      double s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (int th = 0; th < nt; ++th) {
        const double* At = gacc_[static_cast<size_t>(th)].data() + 9 * i;
        for (int c = 0; c < 9; ++c) s[c] += At[c];
      }
      Eigen::Matrix3d M;
      M << s[3], s[6], s[7], s[6], s[4], s[8], s[7], s[8], s[5];
      const Eigen::Vector3d b(s[0], s[1], s[2]);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(M);
      const Eigen::Vector3d lam = es.eigenvalues();  // ascending
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      if (lam(2) > 1e-6)
        for (int e = 0; e < 3; ++e)
          if (lam(e) > 0.1 * lam(2)) {
            const Eigen::Vector3d u = es.eigenvectors().col(e);
            g += u * (u.dot(b) / lam(e));
          }
      grad_[4 * i] = g(0);
      grad_[4 * i + 1] = g(1);
      grad_[4 * i + 2] = g(2);
    }
  }
}

template <class T>
void SphSolver::periods(T* L, T* hL) const {
  for (int a = 0; a < 3; ++a) {
    L[a] = box_.periodic[a] ? static_cast<T>(box_.length(a)) : T(0);
    hL[a] = box_.periodic[a] ? static_cast<T>(0.5 * box_.length(a)) : std::numeric_limits<T>::max();
  }
}

void SphSolver::pad_lists() {
  const size_t n = p_.size();
  // a whole number of the simd loops' 8 lanes and of transposed blocks
  const std::uint32_t W = kBlock;
  const auto ghost = static_cast<std::uint32_t>(n);
  const auto up = [W](size_t c) { return (c + W - 1) / W * W; };
  poff_.assign(n + 1, 0);
  work_.assign(n + 1, 0);
  pnf_.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    // a wall's list holds fluid particles only: it is all one group
    const size_t nf = p_.is_wall(i) ? list_.of(i).size() : list_.split(i), nw = list_.of(i).size() - nf;
    pnf_[i] = static_cast<std::uint32_t>(up(nf));
    poff_[i + 1] = poff_[i] + up(nf) + up(nw);
    // pair work of the fluid loop: its padded partners plus a per-particle part
    work_[i + 1] = work_[i] + (p_.is_wall(i) ? 0 : up(nf) + up(nw) + 16);
  }
  pidx_.resize(poff_[n]);
  // particles whose fluid loop needs the node contact term: membrane nodes, and particles with
  // a membrane node among their (half-list) fluid partners (not needed with the surface contact)
  near_membrane_.assign(n, 0);
  const auto mem = static_cast<std::uint8_t>(Species::membrane);
  if (prm_.contact > 0 && !prm_.contact_surface) {
#pragma omp parallel for schedule(static, 1024)
  for (size_t i = 0; i < n; ++i) {
    if (p_.is_wall(i)) continue;
    bool near = p_.species[i] == mem;
    const auto nb = list_.of(i);
    for (size_t k = 0; k < list_.split(i) && !near; ++k) near = p_.species[nb[k]] == mem;
    near_membrane_[i] = near;
  }
  }
#pragma omp parallel for schedule(static, 1024)
  for (size_t i = 0; i < n; ++i) {
    const auto nb = list_.of(i);
    const size_t nf = p_.is_wall(i) ? nb.size() : list_.split(i);
    std::uint32_t* out = pidx_.data() + poff_[i];
    std::uint32_t* wall = out + pnf_[i];
    std::uint32_t* end = pidx_.data() + poff_[i + 1];
    std::copy(nb.begin(), nb.begin() + static_cast<std::ptrdiff_t>(nf), out);
    std::fill(out + nf, wall, ghost);
    std::copy(nb.begin() + static_cast<std::ptrdiff_t>(nf), nb.end(), wall);
    std::fill(wall + (nb.size() - nf), end, ghost);
  }
}

// The first particle of part k of nt contiguous parts of equal pair work (k = nt: n).
size_t SphSolver::work_split(size_t k, size_t nt) const {
  const size_t n = work_.size() - 1;
  if (k >= nt) return n;
  const std::uint64_t target = work_[n] * k / nt;
  return static_cast<size_t>(std::lower_bound(work_.begin(), work_.end(), target) - work_.begin());
}

// Packs the records of the fluid particles (walls = false; their pressures from the equation
// of state on the way) or of the wall particles (walls = true, after the wall boundary).
template <class T>
void SphSolver::pack(bool walls) {
  const size_t n = p_.size();
  auto& pk = packed<T>();
  if (!walls) pk.resize(n + 1);
  const double mu_wall = prm_.species[static_cast<int>(Species::plasma)].mu;
  const double x0 = box_.lo[0], y0 = box_.lo[1], z0 = box_.lo[2];
  double extent = 0;  // largest |coordinate| of a record
#pragma omp parallel for schedule(static) reduction(max : extent)
  for (size_t i = 0; i < n; ++i) {
    const bool wall = p_.is_wall(i);
    if (wall != walls) continue;
    const auto& sp = prm_.species[p_.species[i]];
    if (!wall) p_.p[i] = pressure_of(p_.rho[i], p_.species[i]);
    Packed<T>& q = pk[i];
    q.x = static_cast<T>(p_.x[i] - x0);
    q.y = static_cast<T>(p_.y[i] - y0);
    q.z = static_cast<T>(p_.z[i] - z0);
    q.vx = static_cast<T>(p_.vx[i]);
    q.vy = static_cast<T>(p_.vy[i]);
    q.vz = static_cast<T>(p_.vz[i]);
    q.cvx = static_cast<T>(wall ? p_.wvx[i] : sp.g[0]);
    q.cvy = static_cast<T>(wall ? p_.wvy[i] : sp.g[1]);
    q.cvz = static_cast<T>(wall ? p_.wvz[i] : sp.g[2]);
    q.pr2 = static_cast<T>(p_.p[i] / (p_.rho[i] * p_.rho[i]));
    q.Vg = static_cast<T>(wall ? p_.m[i] / p_.rho[i] : diffusion_group(p_.species[i], p_.cell[i]));
    q.mu = static_cast<T>(wall ? mu_wall : mu_explicit_of(p_.species[i]));  // the excess: excess_viscosity
    q.dev = static_cast<T>(wall ? 0.0 : p_.rho[i] - sp.rho0);
    q.m = static_cast<T>(p_.m[i]);
    q.rho = static_cast<T>(p_.rho[i]);
    q.inv_rho = static_cast<T>(1.0 / p_.rho[i]);
    extent = std::max({extent, std::abs(p_.x[i] - x0), std::abs(p_.y[i] - y0), std::abs(p_.z[i] - z0)});
  }
  if (!walls) {
    // the ghost partner of the padded lists: all fields 0, and so far from every particle
    // (also after a periodic wrap, which shifts a displacement by one box length, at most the
    // extent) that it lies beyond every support
    for (int a = 0; a < 3; ++a)
      if (box_.periodic[a]) extent = std::max(extent, box_.length(a));
    pk[n] = Packed<T>{};
    pk[n].x = pk[n].y = pk[n].z = static_cast<T>(-(3 * extent + 10 * prm_.h));
  }
}

// Adami, Hu & Adams (2012): wall pressure from the fluid around it (with the body force's
// hydrostatic part), wall density from the equation of state, and the velocity mirrored so
// that the no-slip condition holds on the wall for the viscous term. Reads the fluid records
// (a wall's padded list holds fluid particles only).
template <class T, class Kern, bool PX, bool PY, bool PZ>
void SphSolver::wall_boundary_with(const Kern& kern) {
  const size_t n = p_.size();
  const double c2 = prm_.c * prm_.c;
  T L[3], hL[3];
  periods(L, hL);
  const Packed<T>* __restrict pk = packed<T>().data();
  const double x0 = box_.lo[0], y0 = box_.lo[1], z0 = box_.lo[2];
#pragma omp parallel
  {
  std::vector<T> B;  // the partners' fields, by column
#pragma omp for schedule(dynamic, 512)
  for (size_t w = 0; w < n; ++w) {
    if (!p_.is_wall(w)) continue;
    const T xw = static_cast<T>(p_.x[w] - x0), yw = static_cast<T>(p_.y[w] - y0), zw = static_cast<T>(p_.z[w] - z0);
    const std::uint32_t* J = pidx_.data() + poff_[w];
    const int cnt = static_cast<int>(poff_[w + 1] - poff_[w]);
    if (B.size() < 16 * static_cast<size_t>(cnt)) B.resize(16 * static_cast<size_t>(cnt));
    gather_columns(pk, J, cnt, B.data());
    const Columns<T> b(B.data(), cnt);
    T sw = 0, sp = 0, srho0 = 0, svx = 0, svy = 0, svz = 0;
#pragma omp simd simdlen(8) reduction(+ : sw, sp, srho0, svx, svy, svz)
    for (int k = 0; k < cnt; ++k) {
      const T dx = wrap<PX>(xw - b.x[k], L[0], hL[0]), dy = wrap<PY>(yw - b.y[k], L[1], hL[1]),
              dz = wrap<PZ>(zw - b.z[k], L[2], hL[2]);
      const T W = kern.W(dx * dx + dy * dy + dz * dz);
      // walls do not accelerate (fixed or moving at constant velocity); a fluid record
      // carries its species' body acceleration in cv
      const T gdotr = b.cvx[k] * dx + b.cvy[k] * dy + b.cvz[k] * dz;
      const T pf = b.pr2[k] * b.rho[k] * b.rho[k];
      sw += W;
      sp += (pf + b.rho[k] * gdotr) * W;
      srho0 += (b.rho[k] - b.dev[k]) * W;
      svx += b.vx[k] * W;
      svy += b.vy[k] * W;
      svz += b.vz[k] * W;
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
}

// Pair loop over half lists: each fluid-fluid pair is computed once and applied to both
// particles (antisymmetric momentum exchange, so momentum is conserved to round-off); each
// fluid-wall pair is one-sided. Every thread accumulates into its own arrays, summed in thread
// order afterwards: with a static schedule the result is reproducible for a given thread
// count (and bit-for-bit between runs on one thread).
// The periodic axes are template parameters: the minimum-image correction costs nothing on
// the other axes.
template <class T, class Kern, bool PX, bool PY, bool PZ, bool kCells>
void SphSolver::fluid_rates_with(const Kern& kern) {
  constexpr size_t kPrefetch = 2;  // measured: 2 particles ahead +7 %, 6 ahead +3 %
  const size_t n = p_.size();
  const T diff = static_cast<T>(prm_.delta * prm_.h * prm_.c * 2.0);
  const T hdiff = static_cast<T>(prm_.delta * prm_.h * prm_.c);  // delta-SPH's correction (grad_)
  const bool correct = prm_.diffusion_correction && prm_.delta > 0;
  const double* __restrict G = grad_.data();
  const T all_f = prm_.diffusion_across ? T(1) : T(0);  // 1: density diffusion across groups too
  const bool node_contact = prm_.contact > 0 && !prm_.contact_surface;  // else MembraneContact's
  // contact force: acceleration per unit partner mass at r = 0, and 1 / range (fluid, walls)
  const T kc = static_cast<T>(contact_k());
  const T inv_rc = static_cast<T>(1.0 / (prm_.contact_range * prm_.dp));
  const T inv_rcw = static_cast<T>(1.0 / (prm_.contact_range_wall * prm_.dp));
  const T r_min = static_cast<T>(1e-3 * prm_.dp);  // keeps the direction finite at r -> 0
  T L[3], hL[3];
  periods(L, hL);
  const Packed<T>* __restrict pk = packed<T>().data();
  auto& accs = accumulators<T>();
  const int nt = omp_get_max_threads();
  accs.resize(static_cast<size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    auto& acc = accs[static_cast<size_t>(omp_get_thread_num())];
    acc.assign(4 * (n + 1), T(0));  // interleaved (ax, ay, az, drho) per particle, + the ghost
    T* __restrict A = acc.data();
    std::vector<T> R;  // reactions of one particle's fluid pairs
    std::vector<T> B;  // the partners' fields, by column
    std::vector<T> BG;  // the partners' density gradients, by column (delta-SPH)
    // this thread's contiguous range of particles, of equal pair work (pad_lists)
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    const size_t lo = work_split(t, static_cast<size_t>(omp_get_num_threads()));
    const size_t hi = work_split(t + 1, static_cast<size_t>(omp_get_num_threads()));
    for (size_t i = lo; i < hi; ++i) {
      if (p_.is_wall(i)) continue;
      // particle i's fields as locals: the compiler cannot prove that the scattered reactions
      // do not overwrite them, and reloading them every pair stops the vectoriser
      const Packed<T> a = pk[i];
      const T rhoi = a.rho, inv_rhoi = a.inv_rho, Vi = a.m * a.inv_rho;
      const T gi = a.Vg;            // i's group (fluid record)
      const bool mem_i = gi < T(0);  // a membrane node: contact with every other group
      const T mem_f = mem_i ? T(1) : T(0);
      T ax = 0, ay = 0, az = 0, dr = 0;
      // padded list: fluid partners, then walls, each a whole number of SIMD vectors
      const std::uint32_t* J = pidx_.data() + poff_[i];
      const int cnt = static_cast<int>(poff_[i + 1] - poff_[i]);
      const int nf = static_cast<int>(pnf_[i]);
      // Fluid partners, in two passes: the pair terms in a loop the compiler vectorises (it
      // does not vectorise an indexed read-modify-write), the reactions stored in a contiguous
      // per-thread buffer, interleaved as the accumulators are (ax, ay, az, -drho); then the
      // reactions subtracted from the partners' accumulators, one short vector per pair.
      if (static_cast<int>(R.size()) < 4 * nf) R.resize(4 * static_cast<size_t>(nf));
      if (B.size() < 16 * static_cast<size_t>(cnt)) B.resize(16 * static_cast<size_t>(cnt));
      T* __restrict Rk = R.data();
      if (i + kPrefetch < n) {
        // the partner records of a particle ahead, and the accumulators its fluid partners'
        // reactions go to (read-modify-write)
        const size_t ip = i + kPrefetch;
        const std::uint32_t* Jp = pidx_.data() + poff_[ip];
        const std::uint32_t* Je = pidx_.data() + poff_[ip + 1];
        const std::uint32_t* Jf = p_.is_wall(ip) ? Jp : Jp + pnf_[ip];
        for (; Jp < Je; ++Jp) {
          __builtin_prefetch(pk + *Jp);
          if constexpr (sizeof(Packed<T>) > 64) __builtin_prefetch(reinterpret_cast<const char*>(pk + *Jp) + 64);
          if (Jp < Jf) __builtin_prefetch(A + 4 * static_cast<size_t>(*Jp), 1);
        }
      }
      gather_columns(pk, J, nf, B.data());
      T gix = 0, giy = 0, giz = 0;
      if (correct) {
        if (BG.size() < 3 * static_cast<size_t>(nf)) BG.resize(3 * static_cast<size_t>(nf));
        for (int k = 0; k < nf; ++k) {
          const double* g = G + 4 * static_cast<size_t>(J[k]);
          BG[static_cast<size_t>(k)] = static_cast<T>(g[0]);
          BG[static_cast<size_t>(nf + k)] = static_cast<T>(g[1]);
          BG[static_cast<size_t>(2 * nf + k)] = static_cast<T>(g[2]);
        }
        gix = static_cast<T>(G[4 * i]);
        giy = static_cast<T>(G[4 * i + 1]);
        giz = static_cast<T>(G[4 * i + 2]);
      }
      // the fluid-partner loop; Contact: with the membrane contact term (a membrane node, or a
      // particle with a membrane node among its partners: near_membrane_); Correct: delta-SPH's
      // correction of the density diffusion
      const auto fluid_loop = [&](auto contact, auto correction) {
      constexpr bool Contact = decltype(contact)::value;
      constexpr bool Correct = decltype(correction)::value;
      const T rmin = r_min;  // std::max of a captured reference keeps GCC 12 from vectorising
      const Columns<T> b(B.data(), nf);
      const T* __restrict gx = BG.data();  // empty (null) without the correction: no offset then
      const T* __restrict gy = Correct ? gx + nf : gx;
      const T* __restrict gz = Correct ? gx + 2 * nf : gx;
#pragma omp simd simdlen(8) reduction(+ : ax, ay, az, dr)
      for (int k = 0; k < nf; ++k) {
        const T dx = wrap<PX>(a.x - b.x[k], L[0], hL[0]), dy = wrap<PY>(a.y - b.y[k], L[1], hL[1]),
                dz = wrap<PZ>(a.z - b.z[k], L[2], hL[2]);
        const T r2 = dx * dx + dy * dy + dz * dz;
        const T r = std::sqrt(r2);
        const T F = kern.grad_r(r);  // grad_i W = (dx, dy, dz) F; 0 beyond the support
        // (no early exit beyond the support: a branch costs more than the arithmetic)
        // pressure and (with cells) contact, times m_j (on i) or m_i (on j)
        T fp = -(a.pr2 + b.pr2[k]) * F;
        T same = T(1);
        if constexpr (kCells) {
          // Groups are whole numbers (diffusion_group), so "same group" and "membrane node"
          // are written as arithmetic on them, and mem_i and diffusion_across enter as
          // loop-invariant factors: a comparison of two floats (gj == gi), or a std::max of a
          // captured reference, in this loop stops GCC 12 vectorising it (measured: the coupled
          // loop ran scalar, 2.4x the plasma loop's time per step; ARCHITECTURE.md, Cells).
          const T gj = b.Vg[k];
          const T d_ij = std::abs(gj - gi);  // 0 in one group, >= 1 otherwise
          if constexpr (Contact) {
            // contact: a membrane node against any other group (0 elsewhere and beyond r_c)
            const T other = std::min(T(1), d_ij), node = std::min(T(1), std::max(T(0), -gj));
            const T touch = mem_f * other + (T(1) - mem_f) * node;
            const T s = std::max(T(0), T(1) - r * inv_rc);
            fp += touch * kc * s * s / std::max(r, rmin);
          }
          // density diffusion only within one group (one material of one cell, or the plasma)
          same = all_f + (T(1) - all_f) * std::max(T(0), T(1) - d_ij);
        }
        // Morris viscosity: (mu_i + mu_j) (r . grad W) m_j / (rho_i rho_j r^2) = V_j (mu_i + mu_j) F / rho_i;
        // finite at r -> 0, so no regularising eta^2 is needed (0.01 h^2 biases it by ~1%).
        const T fv = (a.mu + b.mu[k]) * F;
        const T vx = a.vx - b.vx[k], vy = a.vy - b.vy[k], vz = a.vz - b.vz[k];
        const T cont = F * (vx * dx + vy * dy + vz * dz);
        T ddev;
        if constexpr (Correct) {
          // psi_ij = 2 (rho_j - rho_i) + (G_i + G_j) . (r_i - r_j): 0 for a linear density field
          ddev = same * (diff * (b.dev[k] - a.dev) + hdiff * ((gix + gx[k]) * dx + (giy + gy[k]) * dy + (giz + gz[k]) * dz)) * F;
        } else {
          ddev = same * diff * (b.dev[k] - a.dev) * F;
        }
        const T Vj = b.m[k] * b.inv_rho[k], vi = Vj * inv_rhoi, vj = Vi * b.inv_rho[k];
        ax += b.m[k] * fp * dx + vi * fv * vx;
        ay += b.m[k] * fp * dy + vi * fv * vy;
        az += b.m[k] * fp * dz + vi * fv * vz;
        dr += Vj * (rhoi * cont - ddev);
        Rk[4 * k + 0] = a.m * fp * dx + vj * fv * vx;
        Rk[4 * k + 1] = a.m * fp * dy + vj * fv * vy;
        Rk[4 * k + 2] = a.m * fp * dz + vj * fv * vz;
        Rk[4 * k + 3] = -Vi * (b.rho[k] * cont + ddev);
      }
      };
      const bool contact_i = kCells && node_contact && near_membrane_[i];
      if (correct) {
        if (contact_i) fluid_loop(std::true_type{}, std::true_type{});
        else fluid_loop(std::false_type{}, std::true_type{});
      } else {
        if (contact_i) fluid_loop(std::true_type{}, std::false_type{});
        else fluid_loop(std::false_type{}, std::false_type{});
      }
      for (int k = 0; k < nf; ++k) sub4(A + 4 * static_cast<size_t>(J[k]), Rk + 4 * k);
      // Wall partners (one-sided): mirrored velocity for viscosity, the wall's own for
      // continuity, no density diffusion.
      const int nw = cnt - nf;
      gather_columns(pk, J + nf, nw, B.data());
      // Contact: with the membrane-wall contact term (membrane nodes only)
      const auto wall_loop = [&](auto contact) {
      constexpr bool Contact = decltype(contact)::value;
      const T rmin = r_min;  // std::max of a captured reference keeps GCC 12 from vectorising
      const Columns<T> b(B.data(), nw);
#pragma omp simd simdlen(8) reduction(+ : ax, ay, az, dr)
      for (int k = 0; k < nw; ++k) {
        const T dx = wrap<PX>(a.x - b.x[k], L[0], hL[0]), dy = wrap<PY>(a.y - b.y[k], L[1], hL[1]),
                dz = wrap<PZ>(a.z - b.z[k], L[2], hL[2]);
        const T r2 = dx * dx + dy * dy + dz * dz;
        const T F = kern.grad(r2);
        T fp = -(a.pr2 + b.pr2[k]) * F;
        if constexpr (Contact) {
          // contact of a membrane node with the wall (walls: range contact_range_wall dp)
          const T r = std::sqrt(r2), s = std::max(T(0), T(1) - r * inv_rcw);
          fp += kc * s * s / std::max(r, rmin);
        }
        const T fv = (a.mu + b.mu[k]) * F;
        const T vx = a.vx - b.vx[k], vy = a.vy - b.vy[k], vz = a.vz - b.vz[k];
        const T cont = F * ((a.vx - b.cvx[k]) * dx + (a.vy - b.cvy[k]) * dy + (a.vz - b.cvz[k]) * dz);
        const T vi = b.Vg[k] * inv_rhoi;
        ax += b.m[k] * fp * dx + vi * fv * vx;
        ay += b.m[k] * fp * dy + vi * fv * vy;
        az += b.m[k] * fp * dz + vi * fv * vz;
        dr += b.Vg[k] * rhoi * cont;
      }
      };
      if (kCells && mem_i) wall_loop(std::true_type{});
      else wall_loop(std::false_type{});
      T* Ai = A + 4 * i;
      Ai[0] += ax;
      Ai[1] += ay;
      Ai[2] += az;
      Ai[3] += dr;
    }
#pragma omp barrier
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


int SphSolver::diffusion_group(std::uint8_t species, std::int32_t cell) {
  switch (static_cast<Species>(species)) {
    case Species::cytoplasm: return cell + 1;
    case Species::membrane: return -(cell + 1);
    default: return 0;  // plasma (walls are not fluid records)
  }
}

double SphSolver::contact_k() const {
  const double rho_ref = prm_.species[static_cast<int>(Species::plasma)].rho0 * std::pow(prm_.dp, 3);
  return prm_.contact * prm_.c * prm_.c / (prm_.dp * rho_ref);
}

std::vector<SphSolver::VolumeRates> SphSolver::cell_volume_rates(size_t ncells) const {
  const size_t n = p_.size();
  const double diff = prm_.delta * prm_.h * prm_.c * 2.0;
  // delta-SPH's correction with the gradients of the last force evaluation (0 when off)
  const double hdiff = prm_.diffusion_correction ? prm_.delta * prm_.h * prm_.c : 0.0;
  const bool have_grad = grad_.size() >= 4 * n;
  const int nt = omp_get_max_threads();
  std::vector<std::vector<VolumeRates>> part(static_cast<size_t>(nt), std::vector<VolumeRates>(ncells));
  // a particle's share of its cell's content volume: cytoplasm whole, membrane half
  const auto share = [&](size_t i) -> double {
    if (p_.cell[i] < 0 || static_cast<size_t>(p_.cell[i]) >= ncells) return 0;
    return sph::content_share(static_cast<Species>(p_.species[i]));
  };
  // d(m / rho)/dt = -m / rho^2 drho/dt, into the cause's slot
  const auto add = [&](std::vector<VolumeRates>& acc, size_t i, double cont, double dself, double dacross) {
    const double w = share(i);
    if (w == 0) return;
    const double f = -w * p_.m[i] / (p_.rho[i] * p_.rho[i]);
    auto& r = acc[static_cast<size_t>(p_.cell[i])];
    r.continuity += f * cont;
    r.diffusion_own += f * dself;
    r.diffusion_across += f * dacross;
  };
#pragma omp parallel num_threads(nt)
  {
    auto& acc = part[static_cast<size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      if (p_.is_wall(i)) continue;
      const auto nb = list_.of(i);
      const size_t nf = list_.split(i);
      const int gi = diffusion_group(p_.species[i], p_.cell[i]);
      const double dev_i = p_.rho[i] - prm_.species[p_.species[i]].rho0;
      for (size_t k = 0; k < nb.size(); ++k) {
        const size_t j = nb[k];
        const double dx = box_.wrap_delta(0, p_.x[i] - p_.x[j]), dy = box_.wrap_delta(1, p_.y[i] - p_.y[j]),
                     dz = box_.wrap_delta(2, p_.z[i] - p_.z[j]);
        const double F = kernel_.grad_factor(std::sqrt(dx * dx + dy * dy + dz * dz));
        if (F == 0) continue;
        const double Vj = p_.m[j] / p_.rho[j];
        if (k >= nf) {  // a wall partner: continuity with the wall's own velocity
          const double c = F * ((p_.vx[i] - p_.wvx[j]) * dx + (p_.vy[i] - p_.wvy[j]) * dy + (p_.vz[i] - p_.wvz[j]) * dz);
          add(acc, i, Vj * p_.rho[i] * c, 0, 0);
          continue;
        }
        const double Vi = p_.m[i] / p_.rho[i];
        const double c = F * ((p_.vx[i] - p_.vx[j]) * dx + (p_.vy[i] - p_.vy[j]) * dy + (p_.vz[i] - p_.vz[j]) * dz);
        const int gj = diffusion_group(p_.species[j], p_.cell[j]);
        const bool same = gi == gj;
        const double on = prm_.diffusion_across || same ? 1.0 : 0.0;
        double corr = 0;
        if (hdiff != 0 && have_grad)
          corr = hdiff * ((grad_[4 * i] + grad_[4 * j]) * dx + (grad_[4 * i + 1] + grad_[4 * j + 1]) * dy +
                          (grad_[4 * i + 2] + grad_[4 * j + 2]) * dz);
        const double dd = on * (diff * (p_.rho[j] - prm_.species[p_.species[j]].rho0 - dev_i) + corr) * F;
        add(acc, i, Vj * p_.rho[i] * c, same ? -Vj * dd : 0, same ? 0 : -Vj * dd);
        add(acc, j, Vi * p_.rho[j] * c, same ? Vi * dd : 0, same ? 0 : Vi * dd);
      }
    }
  }
  std::vector<VolumeRates> out(ncells);
  for (const auto& a : part)
    for (size_t c = 0; c < ncells; ++c) {
      out[c].continuity += a[c].continuity;
      out[c].diffusion_own += a[c].diffusion_own;
      out[c].diffusion_across += a[c].diffusion_across;
    }
  return out;
}

double SphSolver::nu_max() const {
  double nu = 0;
  for (int k = 0; k < sph::kNumSpecies; ++k)
    if (present_[k]) nu = std::max(nu, mu_explicit_of(k) / prm_.species[k].rho0);
  return nu;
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
  double dt = prm_.cfl * prm_.h / (prm_.c + stats_.max_speed);
  dt = std::min(dt, prm_.visc * prm_.h * prm_.h / nu_max());
  if (stats_.max_accel > 0) dt = std::min(dt, prm_.force * std::sqrt(prm_.h / stats_.max_accel));
  return dt;
}

}  // namespace rbc::flow
