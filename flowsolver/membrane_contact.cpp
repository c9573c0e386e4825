#include "membrane_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <omp.h>

namespace rbc::flow {

using sph::Species;
using V3 = Eigen::Vector3d;

NearestPoint nearest_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, {1, 0, 0}};  // vertex region a
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, {0, 1, 0}};  // vertex region b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {  // edge ab
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {1 - v, v, 0}};
  }
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, {0, 0, 1}};  // vertex region c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {  // edge ac
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {1 - w, 0, w}};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), {0, 1 - w, w}};
  }
  const double sum = va + vb + vc;
  if (sum > 0 && std::isfinite(sum)) {  // the face
    const double v = vb / sum, w = vc / sum;
    return {a + v * ab + w * ac, {1 - v - w, v, w}};
  }
  // degenerate (collinear or coincident corners): the nearest corner
  const double da = ap.squaredNorm(), db = bp.squaredNorm(), dc = cp.squaredNorm();
  if (da <= db && da <= dc) return {a, {1, 0, 0}};
  if (db <= dc) return {b, {0, 1, 0}};
  return {c, {0, 0, 1}};
}

MembraneContact::MembraneContact(const Cells& cells, const sph::Box& box, double k, double range, double skin)
    : cells_(cells), box_(box), k_(k), rc_(range), skin_(skin) {
  stats_.min_distance = rc_;
}

void MembraneContact::rebuild(const sph::ParticleSet& p) {
  const auto& topo = cells_.file().topo;
  const size_t nc = cells_.count(), ntri = topo.triangles.size(), n = p.size();
  // which node of which cell each particle is, from the cells' own lists (not the particles'
  // cell field: a checkpoint's values are not trusted to agree)
  owner_.assign(n, -1);
  corner_.resize(3 * ntri * nc);
  for (size_t c = 0; c < nc; ++c)
    for (int v = 0; v < topo.num_nodes; ++v) owner_[cells_.index_of(c, v)] = static_cast<std::int32_t>(c);
  for (size_t c = 0; c < nc; ++c)
    for (size_t t = 0; t < ntri; ++t)
      for (int k = 0; k < 3; ++k)
        corner_[3 * (c * ntri + t) + static_cast<size_t>(k)] =
            static_cast<std::uint32_t>(cells_.index_of(c, topo.triangles[t][static_cast<size_t>(k)]));
  // displacement from x to particle i's reference position, minimum image
  const auto rel = [&](const V3& x, size_t i) {
    return V3(box_.wrap_delta(0, p.x0[i] - x(0)), box_.wrap_delta(1, p.y0[i] - x(1)), box_.wrap_delta(2, p.z0[i] - x(2)));
  };
  double lmax = 0;
  for (size_t c = 0; c < nc; ++c)
    for (const auto& e : topo.edges) {
      const size_t a = cells_.index_of(c, e[0]), b = cells_.index_of(c, e[1]);
      lmax = std::max(lmax, rel(V3(p.x0[a], p.y0[a], p.z0[a]), b).norm());
    }
  stats_.max_edge = lmax;
  const double near = rc_ + skin_;  // a candidate triangle is this close
  // A grid of the box with cells of about 2 near (fewer where the box is large), each listing
  // the triangles whose bounding box grown by `near` overlaps it: a particle's candidates are
  // among its own cell's triangles, whatever the triangles' size.
  std::array<int, 3> dim{};
  std::array<double, 3> g{};
  double size = 2 * near;
  for (;;) {
    double cells = 1;
    for (int a = 0; a < 3; ++a) {
      dim[static_cast<size_t>(a)] = std::max(1, static_cast<int>(box_.length(a) / size));
      cells *= dim[static_cast<size_t>(a)];
    }
    if (cells <= 8.0 * static_cast<double>(n) + 1e5) break;
    size *= 1.5;
  }
  for (int a = 0; a < 3; ++a) g[static_cast<size_t>(a)] = box_.length(a) / dim[static_cast<size_t>(a)];
  // the grid index range [lo, hi] along axis a of the interval [x0, x1] (periodic axes
  // wrapped, the whole axis where it spans it; walled axes clamped to the box)
  const auto range = [&](int a, double x0, double x1, int& lo, int& hi) {
    const auto A = static_cast<size_t>(a);
    const double l0 = std::floor((x0 - box_.lo[A]) / g[A]), l1 = std::floor((x1 - box_.lo[A]) / g[A]);
    if (!box_.periodic[A]) {
      lo = static_cast<int>(std::clamp(l0, 0.0, dim[A] - 1.0));
      hi = static_cast<int>(std::clamp(l1, 0.0, dim[A] - 1.0));
    } else if (l1 - l0 < dim[A] - 1) {
      lo = static_cast<int>(l0), hi = static_cast<int>(l1);  // wrapped by cell_index
    } else {
      lo = 0, hi = dim[A] - 1;
    }
  };
  const auto wrap = [&](int a, int i) {
    const int d = dim[static_cast<size_t>(a)];
    return ((i % d) + d) % d;
  };
  const auto cell_index = [&](int i, int j, int k) {
    return (static_cast<size_t>(wrap(2, k)) * static_cast<size_t>(dim[1]) + static_cast<size_t>(wrap(1, j))) *
               static_cast<size_t>(dim[0]) + static_cast<size_t>(wrap(0, i));
  };
  const size_t ncells = static_cast<size_t>(dim[0]) * static_cast<size_t>(dim[1]) * static_cast<size_t>(dim[2]);
  // the triangles' boxes (corners unwrapped next to the first), then a counting sort into cells
  std::vector<std::array<int, 6>> span(nc * ntri);
  for (size_t c = 0; c < nc; ++c)
    for (size_t t = 0; t < ntri; ++t) {
      const std::uint32_t* cr = corner_.data() + 3 * (c * ntri + t);
      const V3 x0(p.x0[cr[0]], p.y0[cr[0]], p.z0[cr[0]]);
      V3 lo = x0, hi = x0;
      for (int q = 1; q < 3; ++q) {
        const V3 y = x0 + rel(x0, cr[q]);
        lo = lo.cwiseMin(y);
        hi = hi.cwiseMax(y);
      }
      auto& sp = span[c * ntri + t];
      for (int a = 0; a < 3; ++a) range(a, lo(a) - near, hi(a) + near, sp[static_cast<size_t>(2 * a)], sp[static_cast<size_t>(2 * a + 1)]);
    }
  std::vector<std::uint32_t> start(ncells + 1, 0);
  const auto for_cells = [&](const std::array<int, 6>& sp, auto&& f) {
    for (int k = sp[4]; k <= sp[5]; ++k)
      for (int j = sp[2]; j <= sp[3]; ++j)
        for (int i = sp[0]; i <= sp[1]; ++i) f(cell_index(i, j, k));
  };
  for (const auto& sp : span) for_cells(sp, [&](size_t cell) { ++start[cell + 1]; });
  for (size_t k = 0; k < ncells; ++k) start[k + 1] += start[k];
  std::vector<std::uint32_t> tris(start.back()), fill(start.begin(), start.end() - 1);
  for (size_t id = 0; id < span.size(); ++id)
    for_cells(span[id], [&](size_t cell) { tris[fill[cell]++] = static_cast<std::uint32_t>(id); });
  // each fluid particle against its cell's triangles (not its own membrane's); per-thread
  // parts, in chunks handed out dynamically (the particles near membranes, which do the work,
  // sit in a few stretches of the cell-sorted order: a static split left one thread with
  // most of them), then put in particle order (stable: each particle's own order kept)
  const int nt = omp_get_max_threads();
  std::vector<std::vector<Candidate>> part(static_cast<size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    std::vector<Candidate> out;  // on this thread's stack, not beside the others' headers
#pragma omp for schedule(dynamic, 512) nowait
    for (size_t i = 0; i < n; ++i) {
      if (p.is_wall(i)) continue;
      const V3 xi(p.x0[i], p.y0[i], p.z0[i]);
      int ci[3];
      for (int a = 0; a < 3; ++a) {
        int lo = 0, hi = 0;
        range(a, xi(a), xi(a), lo, hi);
        ci[a] = lo;
      }
      const size_t cell = cell_index(ci[0], ci[1], ci[2]);
      const size_t first = out.size();
      for (std::uint32_t k = start[cell]; k < start[cell + 1]; ++k) {
        const std::uint32_t id = tris[k];
        const auto c = static_cast<std::int32_t>(id / ntri);
        if (owner_[i] == c) continue;  // a membrane with itself: its own terms
        const std::uint32_t* cr = corner_.data() + 3 * static_cast<size_t>(id);
        const NearestPoint np = nearest_on_triangle(V3::Zero(), rel(xi, cr[0]), rel(xi, cr[1]), rel(xi, cr[2]));
        if (np.q.norm() < near) out.push_back({static_cast<std::uint32_t>(i), c, static_cast<std::int32_t>(id % ntri)});
      }
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), [](const Candidate& a, const Candidate& b) {
        return a.cell != b.cell ? a.cell < b.cell : a.triangle < b.triangle;
      });
    }
    part[static_cast<size_t>(omp_get_thread_num())].swap(out);
  }
  cand_.clear();
  for (const auto& v : part) cand_.insert(cand_.end(), v.begin(), v.end());
  std::stable_sort(cand_.begin(), cand_.end(), [](const Candidate& a, const Candidate& b) { return a.particle < b.particle; });
  group_.clear();
  for (size_t k = 0; k < cand_.size(); ++k)
    if (k == 0 || cand_[k].particle != cand_[k - 1].particle || cand_[k].cell != cand_[k - 1].cell)
      group_.push_back(static_cast<std::uint32_t>(k));
  group_.push_back(static_cast<std::uint32_t>(cand_.size()));
  stats_.candidates = cand_.size();
  reset_all_ = true;  // the particles were re-sorted: the indices of touched_ are stale
}

void MembraneContact::add_forces(sph::ParticleSet& p) {
  if (owner_.size() != p.size()) throw std::logic_error("MembraneContact::add_forces: the candidates are not built for these particles");
  const auto cyt = static_cast<std::uint8_t>(Species::cytoplasm);
  if (reset_all_) {
    for (size_t i = 0; i < p.size(); ++i)
      if (!p.is_wall(i) && owner_[i] < 0) p.fx[i] = p.fy[i] = p.fz[i] = 0;
    reset_all_ = false;
  } else {
    for (auto i : touched_) p.fx[i] = p.fy[i] = p.fz[i] = 0;
  }
  touched_.clear();
  const size_t ntri = cells_.file().topo.triangles.size();
  const double r_min = 1e-6 * rc_;
  struct Hit {
    std::uint32_t particle;
    const std::uint32_t* corners;
    std::array<double, 3> w;
    V3 F;
    double d;
  };
  const int nt = omp_get_max_threads();
  std::vector<std::vector<Hit>> part(static_cast<size_t>(nt));
  const auto ngroups = static_cast<std::ptrdiff_t>(group_.empty() ? 0 : group_.size() - 1);
#pragma omp parallel num_threads(nt)
  {
    auto& out = part[static_cast<size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::ptrdiff_t g = 0; g < ngroups; ++g) {
      const std::uint32_t f = cand_[group_[static_cast<size_t>(g)]].particle;
      const int c = cand_[group_[static_cast<size_t>(g)]].cell;
      const V3 xf(p.x[f], p.y[f], p.z[f]);
      const auto rel = [&](size_t i) {
        return V3(box_.wrap_delta(0, p.x[i] - xf(0)), box_.wrap_delta(1, p.y[i] - xf(1)), box_.wrap_delta(2, p.z[i] - xf(2)));
      };
      // the nearest point of the cell's surface among the candidates (the particle at the origin)
      double best = std::numeric_limits<double>::max();
      Hit h{f, nullptr, {0, 0, 0}, V3::Zero(), 0};
      V3 a = V3::Zero(), b = V3::Zero(), e = V3::Zero();
      for (std::uint32_t k = group_[static_cast<size_t>(g)]; k < group_[static_cast<size_t>(g) + 1]; ++k) {
        const std::uint32_t* cr = corner_.data() + 3 * (static_cast<size_t>(c) * ntri + static_cast<size_t>(cand_[k].triangle));
        const V3 ta = rel(cr[0]), tb = rel(cr[1]), tc = rel(cr[2]);
        const NearestPoint np = nearest_on_triangle(V3::Zero(), ta, tb, tc);
        const double d2 = np.q.squaredNorm();
        if (d2 < best) {
          best = d2;
          h.corners = cr;
          h.w = np.w;
          a = ta, b = tb, e = tc;
          h.F = -np.q;  // from the nearest point to the particle
        }
      }
      const double d = std::sqrt(best);
      if (!(d < rc_)) continue;
      V3 u;
      if (d > r_min) {
        u = h.F / d;
      } else {  // on the surface: along the normal, to the side the particle belongs to
        u = (b - a).cross(e - a).normalized();  // outward (triangles are counter-clockwise from outside)
        if (p.species[f] == cyt && p.cell[f] == c) u = -u;
      }
      const double s = 1 - d / rc_;
      h.F = (k_ * p.m[f] * p.m[h.corners[0]] * s * s) * u;
      h.d = d;
      out.push_back(h);
    }
  }
  // applied in a fixed order (thread order, particles within a thread ascending): reproducible
  size_t active = 0;
  double dmin = rc_;
  for (const auto& v : part)
    for (const Hit& h : v) {
      const size_t f = h.particle;
      p.fx[f] += h.F(0);
      p.fy[f] += h.F(1);
      p.fz[f] += h.F(2);
      if (owner_[f] < 0) touched_.push_back(h.particle);  // a node's force is set anew by the membrane's
      for (int q = 0; q < 3; ++q) {
        const size_t m = h.corners[q];
        p.fx[m] -= h.w[static_cast<size_t>(q)] * h.F(0);
        p.fy[m] -= h.w[static_cast<size_t>(q)] * h.F(1);
        p.fz[m] -= h.w[static_cast<size_t>(q)] * h.F(2);
      }
      ++active;
      dmin = std::min(dmin, h.d);
    }
  stats_.active = active;
  stats_.max_active = std::max(stats_.max_active, active);
  stats_.min_distance = std::min(stats_.min_distance, dmin);
}

}  // namespace rbc::flow
