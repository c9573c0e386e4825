// Whole-surface geometric quantities used by several terms and by the measures.
#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc {

std::vector<double> triangle_areas(const Topology& t, ConstPointsRef x) {
  std::vector<double> a(t.triangles.size());
  for (size_t f = 0; f < a.size(); ++f) {
    const auto& tr = t.triangles[f];
    a[f] = geom::triangle_area(x.col(tr[0]), x.col(tr[1]), x.col(tr[2]));
  }
  return a;
}

double surface_area(const Topology& t, ConstPointsRef x) {
  double A = 0;
  for (double a : triangle_areas(t, x)) A += a;
  return A;
}

double enclosed_volume(const Topology& t, ConstPointsRef x) {
  // Relative to the first node, so the result does not lose digits far from the origin.
  const Eigen::Vector3d o = x.col(0);
  double V = 0;
  for (const auto& tr : t.triangles)
    V += geom::triangle_volume(x.col(tr[0]) - o, x.col(tr[1]) - o, x.col(tr[2]) - o);
  return V;
}

std::vector<double> edge_lengths(const Topology& t, ConstPointsRef x) {
  std::vector<double> L(t.edges.size());
  for (size_t e = 0; e < L.size(); ++e) L[e] = (x.col(t.edges[e][1]) - x.col(t.edges[e][0])).norm();
  return L;
}

std::vector<double> hinge_angles(const Topology& t, ConstPointsRef x) {
  std::vector<double> th(t.hinges.size());
  for (size_t e = 0; e < th.size(); ++e) th[e] = geom::hinge_angle(t.hinges[e], x);
  return th;
}

std::vector<double> node_areas(const Topology& t, ConstPointsRef x) {
  std::vector<double> Ai(t.num_nodes, 0.0);
  const auto a = triangle_areas(t, x);
  for (size_t f = 0; f < a.size(); ++f)
    for (int v : t.triangles[f]) Ai[v] += a[f] / 3.0;
  return Ai;
}

}  // namespace rbc
