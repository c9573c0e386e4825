#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"
#include "rbc/mesh.hpp"
#include "test_support.hpp"

using namespace rbc;

TEST(SphereMesh, Default954HasExactCounts) {
  const auto m = test::sphere();
  EXPECT_EQ(m.topo.num_nodes, 954);
  EXPECT_EQ(m.topo.edges.size(), 2856u);
  EXPECT_EQ(m.topo.triangles.size(), 1904u);
  EXPECT_EQ(m.topo.hinges.size(), 2856u);
  EXPECT_EQ(m.topo.euler_characteristic(), 2);
}

class SphereMeshCounts : public ::testing::TestWithParam<int> {};

TEST_P(SphereMeshCounts, ClosedOrientedManifold) {
  const int n = GetParam();
  const auto m = test::sphere(n);
  const auto& t = m.topo;
  EXPECT_EQ(t.euler_characteristic(), 2);
  EXPECT_EQ(static_cast<int>(t.edges.size()), 3 * n - 6);
  // every edge shared by exactly two triangles, once in each direction
  std::map<std::pair<int, int>, int> dir;
  for (const auto& tr : t.triangles)
    for (int c = 0; c < 3; ++c) ++dir[{tr[c], tr[(c + 1) % 3]}];
  for (const auto& e : t.edges) {
    EXPECT_EQ((dir[{e[0], e[1]}]), 1);
    EXPECT_EQ((dir[{e[1], e[0]}]), 1);
  }
  // outward orientation: every triangle normal points away from the centre
  for (const auto& tr : t.triangles) {
    const Eigen::Vector3d a = m.x.col(tr[0]), b = m.x.col(tr[1]), c = m.x.col(tr[2]);
    EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0.0);
  }
  // hinges: t1 = (i, j, k), t2 = (j, i, l) really are triangles of the mesh
  std::map<std::pair<int, int>, int> opp;
  for (const auto& tr : t.triangles)
    for (int c = 0; c < 3; ++c) opp[{tr[c], tr[(c + 1) % 3]}] = tr[(c + 2) % 3];
  for (const auto& h : t.hinges) {
    EXPECT_EQ((opp[{h.i, h.j}]), h.k);
    EXPECT_EQ((opp[{h.j, h.i}]), h.l);
  }
  EXPECT_GT(enclosed_volume(t, m.x), 0.0);
}

INSTANTIATE_TEST_SUITE_P(NodeCounts, SphereMeshCounts, ::testing::Values(12, 50, 600, 954, 1500));

TEST(SphereMesh, AreaAndVolumeNearAnalytic) {
  const double R = 3.1;
  const auto m = test::sphere(954, R);
  const double A = surface_area(m.topo, m.x), V = enclosed_volume(m.topo, m.x);
  const double Aex = 4 * std::numbers::pi * R * R, Vex = 4.0 / 3.0 * std::numbers::pi * R * R * R;
  EXPECT_LT(std::abs(A / Aex - 1), 0.005) << "A = " << A;
  EXPECT_LT(std::abs(V / Vex - 1), 0.01) << "V = " << V;
  EXPECT_LT(A, Aex);  // inscribed polyhedron
}

TEST(SphereMesh, EvenlySpread) {
  const auto m = test::sphere();
  const auto q = mesh_quality(m.topo, m.x);
  std::printf("954-node mesh: edge min %.4f mean %.4f max %.4f um, min angle %.2f deg\n", q.edge_min,
              q.edge_mean, q.edge_max, q.min_angle_deg);
  EXPECT_NEAR(q.edge_mean, 0.38, 0.02);
  EXPECT_GT(q.edge_min, 0.3);
  EXPECT_LT(q.edge_max, 0.52);
  EXPECT_GT(q.min_angle_deg, 35.0);  // no slivers
}

TEST(SphereMesh, Deterministic) {
  const auto a = test::sphere(600), b = test::sphere(600);
  EXPECT_EQ(a.topo.triangles, b.topo.triangles);
  EXPECT_TRUE((a.x.array() == b.x.array()).all());
}

TEST(SphereMesh, RejectsTooFewNodes) { EXPECT_THROW(make_sphere_mesh(11, 3.1), std::invalid_argument); }

TEST(Topology, RejectsOpenSurface) {
  // a single triangle is not closed
  EXPECT_THROW(Topology::from_triangles(3, {{0, 1, 2}}), std::runtime_error);
}

TEST(Topology, RejectsInconsistentOrientation) {
  auto m = test::sphere(50);
  auto tris = m.topo.triangles;
  std::swap(tris[0][1], tris[0][2]);
  EXPECT_THROW(Topology::from_triangles(50, tris), std::runtime_error);
}
