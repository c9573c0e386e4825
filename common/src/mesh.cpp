#include "rbc/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rbc/geometry.hpp"

namespace rbc {

Topology Topology::from_triangles(int num_nodes, std::vector<Triangle> triangles) {
  Topology t;
  t.num_nodes = num_nodes;
  t.triangles = std::move(triangles);
  // directed edge (a, b) -> (triangle, opposite node)
  std::map<std::pair<int, int>, std::pair<int, int>> directed;
  for (size_t f = 0; f < t.triangles.size(); ++f) {
    const auto& tri = t.triangles[f];
    for (int c = 0; c < 3; ++c) {
      const int a = tri[c], b = tri[(c + 1) % 3], o = tri[(c + 2) % 3];
      if (a < 0 || a >= num_nodes || a == b || b == o || a == o)
        throw std::runtime_error("triangle " + std::to_string(f) + " has invalid node indices");
      if (!directed.emplace(std::make_pair(a, b), std::make_pair(static_cast<int>(f), o)).second)
        throw std::runtime_error("directed edge (" + std::to_string(a) + "," + std::to_string(b) +
                                 ") appears twice: surface not consistently oriented or "
                                 "not manifold");
    }
  }
  for (const auto& [ab, fo] : directed) {
    const auto [a, b] = ab;
    if (a > b) continue;
    const auto rev = directed.find({b, a});
    if (rev == directed.end())
      throw std::runtime_error("edge (" + std::to_string(a) + "," + std::to_string(b) +
                               ") has only one triangle: surface is not closed");
    t.edges.push_back({a, b});
    // t1 = (a, b, k) holds the directed edge a->b; t2 = (b, a, l) holds b->a.
    t.hinges.push_back({a, b, fo.second, rev->second.second});
  }
  std::vector<char> used(num_nodes, 0);
  for (const auto& tri : t.triangles)
    for (int v : tri) used[v] = 1;
  if (std::find(used.begin(), used.end(), 0) != used.end())
    throw std::runtime_error("some nodes belong to no triangle");
  return t;
}

MeshQuality mesh_quality(const Topology& topo, ConstPointsRef x) {
  MeshQuality q{1e300, 0.0, 0.0, 180.0};
  for (const auto& e : topo.edges) {
    const double L = (x.col(e[0]) - x.col(e[1])).norm();
    q.edge_min = std::min(q.edge_min, L);
    q.edge_max = std::max(q.edge_max, L);
    q.edge_mean += L;
  }
  q.edge_mean /= static_cast<double>(topo.edges.size());
  for (const auto& t : topo.triangles) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d u = x.col(t[(c + 1) % 3]) - x.col(t[c]);
      const Eigen::Vector3d v = x.col(t[(c + 2) % 3]) - x.col(t[c]);
      const double ang = std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / std::numbers::pi;
      q.min_angle_deg = std::min(q.min_angle_deg, ang);
    }
  }
  return q;
}

namespace {

// Fibonacci lattice: near-uniform and deterministic.
Points fibonacci_sphere(int n) {
  Points x(3, n);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    x.col(i) << r * std::cos(phi), r * std::sin(phi), z;
  }
  return x;
}

// Tangential relaxation on the unit sphere by short-range pair repulsion (a truncated
// Thomson problem): evens out the node spacing left by the Fibonacci lattice, in particular
// around the 12 (or more) nodes of valence 5. The pairs within the cutoff come from a cell grid
// (O(N) per iteration instead of O(N^2): 10 000 nodes took 21.6 s), each node's partners j > i
// in ascending order, so that every force is summed in the order of the all-pairs loop it
// replaces: the same mesh, bit for bit.
void relax_on_sphere(Points& x, int iterations, const std::function<void(int, int)>& progress) {
  const int n = static_cast<int>(x.cols());
  const double spacing = std::sqrt(4.0 * std::numbers::pi / n);  // mean node spacing
  const double cutoff = 2.5 * spacing;
  const int cells = std::max(1, static_cast<int>(std::floor(2.0 / cutoff)));  // per axis over [-1, 1]
  const double inv = cells / 2.0;
  auto cell_of = [&](double v) { return std::clamp(static_cast<int>((v + 1.0) * inv), 0, cells - 1); };
  std::vector<int> head, next(static_cast<size_t>(n)), partners;
  Points f(3, n);
  for (int it = 0; it < iterations; ++it) {
    if (progress && it % 20 == 0) progress(it, iterations);
    head.assign(static_cast<size_t>(cells) * cells * cells, -1);
    for (int i = n - 1; i >= 0; --i) {  // each cell's list in ascending index
      const size_t c = (static_cast<size_t>(cell_of(x(0, i))) * cells + cell_of(x(1, i))) * cells + cell_of(x(2, i));
      next[static_cast<size_t>(i)] = head[c];
      head[c] = i;
    }
    f.setZero();
    for (int i = 0; i < n; ++i) {
      partners.clear();
      const int ci = cell_of(x(0, i)), cj = cell_of(x(1, i)), ck = cell_of(x(2, i));
      for (int a = std::max(0, ci - 1); a <= std::min(cells - 1, ci + 1); ++a)
        for (int b = std::max(0, cj - 1); b <= std::min(cells - 1, cj + 1); ++b)
          for (int c = std::max(0, ck - 1); c <= std::min(cells - 1, ck + 1); ++c)
            for (int j = head[(static_cast<size_t>(a) * cells + b) * cells + c]; j >= 0; j = next[static_cast<size_t>(j)])
              if (j > i) partners.push_back(j);
      std::sort(partners.begin(), partners.end());
      for (const int j : partners) {
        const Eigen::Vector3d d = x.col(i) - x.col(j);
        const double r = d.norm();
        if (r >= cutoff) continue;
        // soft repulsion (1/r^2 shifted to zero at the cutoff)
        const double w = (1.0 / (r * r) - 1.0 / (cutoff * cutoff)) / r;
        f.col(i) += w * d;
        f.col(j) -= w * d;
      }
    }
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d t = f.col(i) - f.col(i).dot(x.col(i)) * x.col(i);  // tangential part
      x.col(i) = (x.col(i) + 0.02 * spacing * spacing * spacing * t).normalized();
    }
  }
  if (progress) progress(iterations, iterations);
}

}  // namespace

SurfaceMesh make_sphere_mesh(int num_nodes, double radius, const std::function<void(int, int)>& progress) {
  if (num_nodes < 12) throw std::invalid_argument("sphere mesh needs at least 12 nodes");
  if (num_nodes > kMaxSphereNodes)
    throw std::invalid_argument("sphere mesh: " + std::to_string(num_nodes) + " nodes, at most " +
                                std::to_string(kMaxSphereNodes));
  if (!(radius > 0) || !std::isfinite(radius)) throw std::invalid_argument("sphere radius must be positive and finite");
  Points x = fibonacci_sphere(num_nodes);
  relax_on_sphere(x, 200, progress);
  SurfaceMesh m{Topology::from_triangles(num_nodes, convex_hull_triangles(x)), radius * x};
  return m;
}

}  // namespace rbc
