// CGAL is header-heavy: it is kept to this one translation unit.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <map>
#include <stdexcept>

#include "rbc/mesh.hpp"

namespace rbc {

std::vector<Triangle> convex_hull_triangles(ConstPointsRef x) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using P = K::Point_3;
  using Mesh = CGAL::Surface_mesh<P>;
  std::vector<P> pts;
  pts.reserve(x.cols());
  std::map<P, int> index;
  for (int i = 0; i < x.cols(); ++i) {
    pts.emplace_back(x(0, i), x(1, i), x(2, i));
    index.emplace(pts.back(), i);
  }
  Mesh hull;
  CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
  if (static_cast<long>(hull.number_of_vertices()) != x.cols())
    throw std::runtime_error("convex hull has " + std::to_string(hull.number_of_vertices()) +
                             " vertices, expected " + std::to_string(x.cols()) +
                             ": some points are not on the convex surface");
  std::vector<Triangle> tris;
  tris.reserve(hull.number_of_faces());
  for (auto f : hull.faces()) {
    Triangle t{};
    int c = 0;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      if (c >= 3) throw std::runtime_error("convex hull face is not a triangle");
      t[c++] = index.at(hull.point(v));
    }
    // CGAL orients hull faces outward (counter-clockwise from outside). Rotate so the
    // smallest index comes first (orientation kept), then sort: the result does not depend on
    // CGAL's internal (randomised) insertion order.
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    tris.push_back(t);
  }
  std::sort(tris.begin(), tris.end());
  return tris;
}

}  // namespace rbc
