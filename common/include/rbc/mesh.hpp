#pragma once
// Closed triangulated surface: node positions plus the derived topology that every membrane
// term needs (springs = unique edges, hinges = pairs of triangles sharing an edge).
#include <Eigen/Dense>
#include <array>
#include <functional>
#include <vector>

namespace rbc {

using Points = Eigen::Matrix3Xd;                       // one column per node (x, y, z)
using PointsRef = Eigen::Ref<Points>;
using ConstPointsRef = Eigen::Ref<const Points>;

using Triangle = std::array<int, 3>;  // counter-clockwise seen from outside
using Edge = std::array<int, 2>;      // i < j

// Two triangles sharing the edge (i, j): t1 = (i, j, k), t2 = (j, i, l), both oriented
// outward. The signed dihedral angle of the hinge is positive where the surface is convex.
struct Hinge {
  int i, j, k, l;
};

struct Topology {
  std::vector<Triangle> triangles;
  std::vector<Edge> edges;    // springs, sorted
  std::vector<Hinge> hinges;  // hinges[e] belongs to edges[e]
  int num_nodes = 0;

  // Builds edges and hinges from consistently oriented triangles. Throws std::runtime_error
  // if the surface is not a closed, consistently oriented 2-manifold.
  static Topology from_triangles(int num_nodes, std::vector<Triangle> triangles);

  int euler_characteristic() const {
    return num_nodes - static_cast<int>(edges.size()) + static_cast<int>(triangles.size());
  }
};

struct MeshQuality {
  double edge_min, edge_mean, edge_max;
  double min_angle_deg;  // smallest interior angle over all triangles
};

MeshQuality mesh_quality(const Topology& topo, ConstPointsRef x);

// Nodes spread evenly on a sphere (Fibonacci lattice, then relaxed by tangential repulsion),
// triangulated as their convex hull (CGAL) and oriented outward.
struct SurfaceMesh {
  Topology topo;
  Points x;
};
// The sphere mesh: a Fibonacci lattice of num_nodes (12 .. kMaxSphereNodes) relaxed on the sphere
// (200 iterations, O(N) each), then triangulated. `progress` (if set) is called with
// (iteration, iterations) every 20 iterations and at the end.
inline constexpr int kMaxSphereNodes = 200000;
SurfaceMesh make_sphere_mesh(int num_nodes, double radius, const std::function<void(int, int)>& progress = {});

// Triangulates points that lie on a convex surface (CGAL convex hull). Returns outward
// oriented triangles. Throws if some point is not a hull vertex.
std::vector<Triangle> convex_hull_triangles(ConstPointsRef x);

}  // namespace rbc
