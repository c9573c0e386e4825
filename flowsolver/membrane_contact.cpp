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

MembraneContact::MembraneContact(const Cells& cells, const sph::Box& box, double k, double range, double list_reach,
                                 double skin)
    : cells_(cells), box_(box), k_(k), rc_(range), reach_(list_reach), skin_(skin) {
  const auto& topo = cells_.file().topo;
  tri_off_.assign(static_cast<size_t>(topo.num_nodes) + 1, 0);
  for (const auto& t : topo.triangles)
    for (int v : t) ++tri_off_[static_cast<size_t>(v) + 1];
  for (size_t n = 0; n < static_cast<size_t>(topo.num_nodes); ++n) tri_off_[n + 1] += tri_off_[n];
  tri_of_node_.resize(tri_off_.back());
  std::vector<std::uint32_t> fill(tri_off_.begin(), tri_off_.end() - 1);
  for (size_t t = 0; t < topo.triangles.size(); ++t)
    for (int v : topo.triangles[t]) tri_of_node_[fill[static_cast<size_t>(v)]++] = static_cast<std::uint32_t>(t);
  stats_.min_distance = rc_;
}

void MembraneContact::rebuild(const sph::ParticleSet& p, const sph::VerletList& lists) {
  const auto& topo = cells_.file().topo;
  const size_t nc = cells_.count(), ntri = topo.triangles.size(), n = p.size();
  // which node of which cell each particle is, from the cells' own lists (not the particles'
  // cell field: a checkpoint's values are not trusted to agree)
  local_.assign(n, -1);
  owner_.assign(n, -1);
  corner_.resize(3 * ntri * nc);
  for (size_t c = 0; c < nc; ++c)
    for (int v = 0; v < topo.num_nodes; ++v) {
      local_[cells_.index_of(c, v)] = v;
      owner_[cells_.index_of(c, v)] = static_cast<std::int32_t>(c);
    }
  for (size_t c = 0; c < nc; ++c)
    for (size_t t = 0; t < ntri; ++t)
      for (int k = 0; k < 3; ++k)
        corner_[3 * (c * ntri + t) + static_cast<size_t>(k)] =
            static_cast<std::uint32_t>(cells_.index_of(c, topo.triangles[t][static_cast<size_t>(k)]));
  const auto ref = [&](size_t i) { return V3(p.x0[i], p.y0[i], p.z0[i]); };
  // displacement from particle f to a point, minimum image
  const auto rel = [&](const V3& xf, size_t i) {
    return V3(box_.wrap_delta(0, p.x0[i] - xf(0)), box_.wrap_delta(1, p.y0[i] - xf(1)), box_.wrap_delta(2, p.z0[i] - xf(2)));
  };
  // the longest edge now: every point of a triangle is within L_max / sqrt(3) of its nearest
  // corner (the circumradius of an acute triangle, whose largest angle is at least 60 degrees,
  // is L_max / (2 sin A) <= L_max / sqrt(3); an obtuse one's farthest point is on its longest
  // edge, nearer), so a triangle within D of a particle has a corner within D + L_max / sqrt(3)
  double lmax = 0;
  for (size_t c = 0; c < nc; ++c)
    for (const auto& e : topo.edges) {
      const size_t a = cells_.index_of(c, e[0]), b = cells_.index_of(c, e[1]);
      lmax = std::max(lmax, rel(ref(a), b).norm());
    }
  stats_.max_edge = lmax;
  const double near = rc_ + skin_;                       // a candidate triangle is this close
  const double reach = 0.999 * reach_;                    // every pair this close is listed
  const double cover = near + lmax / std::sqrt(3.0);
  const double search = std::min(cover, reach);           // some corner of a candidate is this close
  if (cover > reach) ++stats_.long_edges;
  const double s2 = search * search;
  const int nt = omp_get_max_threads();
  std::vector<std::vector<Candidate>> part(static_cast<size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    auto& out = part[static_cast<size_t>(omp_get_thread_num())];
    // particle f against the triangles of node m's membrane around m; a triangle is taken from
    // its first corner (in its own order) within `search` of f, so each is taken once
    const auto consider = [&](size_t f, size_t m) {
      const int c = owner_[m];
      if (owner_[f] == c) return;  // a membrane with itself: its own terms
      const V3 xf = ref(f);
      if (rel(xf, m).squaredNorm() >= s2) return;
      const auto v = static_cast<size_t>(local_[m]);
      for (std::uint32_t k = tri_off_[v]; k < tri_off_[v + 1]; ++k) {
        const std::uint32_t t = tri_of_node_[k];
        const std::uint32_t* cr = corner_.data() + 3 * (static_cast<size_t>(c) * ntri + t);
        bool first = true;
        for (int q = 0; q < 3 && cr[q] != m; ++q) first = first && rel(xf, cr[q]).squaredNorm() >= s2;
        if (!first) continue;
        const NearestPoint np = nearest_on_triangle(V3::Zero(), rel(xf, cr[0]), rel(xf, cr[1]), rel(xf, cr[2]));
        if (np.q.norm() < near) out.push_back({static_cast<std::uint32_t>(f), c, static_cast<std::int32_t>(t)});
      }
    };
#pragma omp for schedule(static, 1024)
    for (size_t i = 0; i < n; ++i) {
      if (p.is_wall(i)) continue;
      const auto nb = lists.of(i);
      const size_t nf = lists.split(i);
      const bool mi = local_[i] >= 0;
      for (size_t k = 0; k < nf; ++k) {
        const size_t j = nb[k];
        if (mi) consider(j, i);
        if (local_[j] >= 0) consider(i, j);
      }
    }
  }
  cand_.clear();
  for (const auto& v : part) cand_.insert(cand_.end(), v.begin(), v.end());
  std::sort(cand_.begin(), cand_.end(), [](const Candidate& a, const Candidate& b) {
    return a.particle != b.particle ? a.particle < b.particle : a.cell != b.cell ? a.cell < b.cell : a.triangle < b.triangle;
  });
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
  stats_.min_distance = dmin;
}

}  // namespace rbc::flow
