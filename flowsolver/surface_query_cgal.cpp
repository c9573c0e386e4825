// CGAL AABB trees for the inside test and wall distances (kept in one translation unit).
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <stdexcept>

#include "geometry.hpp"

namespace rbc::flow {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using Mesh = CGAL::Surface_mesh<P3>;
using Tri = K::Triangle_3;
using TriIt = std::vector<Tri>::const_iterator;
using TriPrimitive = CGAL::AABB_triangle_primitive<K, TriIt>;
using TriTree = CGAL::AABB_tree<CGAL::AABB_traits<K, TriPrimitive>>;

struct SurfaceQuery::Impl {
  Mesh mesh;
  std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, K>> side;
  std::vector<Tri> lateral;
  TriTree tree;
};

SurfaceQuery::SurfaceQuery(const WallSurface& s) : impl_(std::make_unique<Impl>()) {
  std::vector<Mesh::Vertex_index> v;
  for (long i = 0; i < s.x.cols(); ++i) v.push_back(impl_->mesh.add_vertex(P3(s.x(0, i), s.x(1, i), s.x(2, i))));
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tr = s.triangles[t];
    if (impl_->mesh.add_face(v[tr[0]], v[tr[1]], v[tr[2]]) == Mesh::null_face())
      throw std::runtime_error("wall surface: CGAL rejected triangle " + std::to_string(t));
    if (!s.cap[t])
      impl_->lateral.emplace_back(P3(s.x(0, tr[0]), s.x(1, tr[0]), s.x(2, tr[0])),
                                  P3(s.x(0, tr[1]), s.x(1, tr[1]), s.x(2, tr[1])),
                                  P3(s.x(0, tr[2]), s.x(1, tr[2]), s.x(2, tr[2])));
  }
  if (impl_->lateral.empty()) throw std::runtime_error("wall surface has no wall triangles (all caps)");
  impl_->side = std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, K>>(impl_->mesh);
  impl_->tree.insert(impl_->lateral.begin(), impl_->lateral.end());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
  (void)inside(0, 0, 0);  // builds the side-of tree now, not lazily inside a parallel loop
}

SurfaceQuery::~SurfaceQuery() = default;

bool SurfaceQuery::inside(double x, double y, double z) const {
  return (*impl_->side)(P3(x, y, z)) == CGAL::ON_BOUNDED_SIDE;
}

double SurfaceQuery::distance(double x, double y, double z) const {
  return std::sqrt(impl_->tree.squared_distance(P3(x, y, z)));
}

double SurfaceQuery::signed_distance(double x, double y, double z) const {
  const P3 p(x, y, z);
  const auto hit = impl_->tree.closest_point_and_primitive(p);
  const K::Vector_3 d = p - hit.first;
  const double dist = std::sqrt(d.squared_length());
  const Tri& t = *hit.second;
  const K::Vector_3 n = CGAL::cross_product(t[1] - t[0], t[2] - t[0]);  // outward (the surface's orientation)
  const double nn = std::sqrt(n.squared_length());
  const double c = nn > 0 && dist > 0 ? d * n / (nn * dist) : 0.0;
  // the nearest triangle's side where the direction is clear; the inside test where the nearest
  // point is on an edge or a corner seen from the side (|cos| small) or the point is on the surface
  const bool in = std::abs(c) > 0.5 ? c < 0 : inside(x, y, z);
  return in ? dist : -dist;
}

}  // namespace rbc::flow
