// Every membrane term's analytic forces against central finite differences of its energy,
// reference energies, momentum and angular-momentum conservation of the membrane forces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "rbc/geometry.hpp"
#include "rbc/measures.hpp"
#include "rbc/membrane.hpp"
#include "rbc/units.hpp"
#include "rest_shape.hpp"
#include "test_support.hpp"

using namespace rbc;

namespace {

struct Setup {
  SurfaceMesh s;
  TopologyPtr topo;
  MembraneReference ref;
};

Setup make_setup(int n = 954) {
  Setup st{test::sphere(n), nullptr, {}};
  st.topo = std::make_shared<const Topology>(st.s.topo);
  st.ref = MembraneReference::from_sphere(*st.topo, st.s.x, 0.6);
  return st;
}

std::vector<std::unique_ptr<MembraneTerm>> all_terms(const Setup& st) {
  const auto m = MembraneModuli::defaults();
  std::vector<std::unique_ptr<MembraneTerm>> t;
  t.push_back(make_stretching(st.topo, {m.K_S, st.ref.spring_length}));
  t.push_back(make_published_bending(st.topo, {m.K_B, {}}));
  t.push_back(make_helfrich_bending(st.topo, {m.kappa()}));
  t.push_back(make_local_area(st.topo, {m.K_a, st.ref.triangle_area}));
  t.push_back(make_global_area(st.topo, {m.K_A, st.ref.A0}));
  t.push_back(make_volume(st.topo, {m.K_V, st.ref.V0}));
  return t;
}

void check_fd(const MembraneTerm& term, const Points& x, const std::string& what) {
  Points f = Points::Zero(3, x.cols());
  const double E = term.add_forces(x, f);
  EXPECT_NEAR(E, term.energy(x), 1e-12 * std::abs(E)) << term.name();
  const Points ffd = test::fd_forces([&](const Points& y) { return term.energy(y); }, x, 1e-5);
  const double err = test::relative_force_error(f, ffd);
  EXPECT_LE(err, 1e-6) << term.name() << " on " << what;
  std::vector<double> ne(x.cols(), 0.0);
  term.add_node_energy(x, ne);
  double s = 0;
  for (double v : ne) s += v;
  EXPECT_NEAR(s, E, 1e-10 * std::abs(E) + 1e-300) << term.name() << ": node energies must sum to E";
}

}  // namespace

TEST(Dihedral, SignConvexPositiveAndFlatZero) {
  using V = Eigen::Vector3d;
  // flat: i, j on the x axis, k above (y>0), l below (y<0), all in z = 0
  const V xi(0, 0, 0), xj(1, 0, 0), xk(0.5, 1, 0), xl(0.5, -1, 0);
  EXPECT_EQ(geom::dihedral_angle(xi, xj, xk, xl), 0.0);
  // outward normal of (i, j, k) is +z. Fold both wings down (-z): a convex ridge.
  const V kd(0.5, 1, -0.3), ld(0.5, -1, -0.3);
  EXPECT_GT(geom::dihedral_angle(xi, xj, kd, ld), 0.0);
  const V ku(0.5, 1, 0.3), lu(0.5, -1, 0.3);
  EXPECT_LT(geom::dihedral_angle(xi, xj, ku, lu), 0.0);
  // the sphere mesh is convex everywhere
  const auto m = test::sphere(200);
  for (double th : hinge_angles(m.topo, m.x)) EXPECT_GT(th, 0.0);
}

TEST(Dihedral, GradientMatchesFiniteDifferencesIncludingNearFlat) {
  using V = Eigen::Vector3d;
  for (double z : {-0.4, -1e-3, -1e-7, 0.0, 1e-7, 1e-3, 0.4}) {
    V x[4] = {V(0.01, 0.02, 0), V(1, -0.03, 0.01), V(0.4, 0.9, z), V(0.6, -1.1, z * 0.7)};
    V g[4];
    geom::dihedral_angle_grad(x[0], x[1], x[2], x[3], g[0], g[1], g[2], g[3]);
    const double h = 1e-6;
    for (int n = 0; n < 4; ++n) {
      for (int c = 0; c < 3; ++c) {
        V xp[4] = {x[0], x[1], x[2], x[3]}, xm[4] = {x[0], x[1], x[2], x[3]};
        xp[n](c) += h;
        xm[n](c) -= h;
        const double fd = (geom::dihedral_angle(xp[0], xp[1], xp[2], xp[3]) -
                           geom::dihedral_angle(xm[0], xm[1], xm[2], xm[3])) / (2 * h);
        EXPECT_NEAR(g[n](c), fd, 1e-8) << "z=" << z << " node " << n << " comp " << c;
      }
    }
  }
}

TEST(TriangleArea, GradientMatchesFiniteDifferences) {
  using V = Eigen::Vector3d;
  V x[3] = {V(0.1, 0.2, 0.3), V(1.1, 0.1, -0.2), V(0.3, 0.8, 0.5)};
  V g[3];
  geom::triangle_area_grad(x[0], x[1], x[2], g[0], g[1], g[2]);
  for (int n = 0; n < 3; ++n)
    for (int c = 0; c < 3; ++c) {
      V p[3] = {x[0], x[1], x[2]}, m[3] = {x[0], x[1], x[2]};
      p[n](c) += 1e-6;
      m[n](c) -= 1e-6;
      const double fd = (geom::triangle_area(p[0], p[1], p[2]) - geom::triangle_area(m[0], m[1], m[2])) / 2e-6;
      EXPECT_NEAR(g[n](c), fd, 1e-9);
    }
}

class TermForces : public ::testing::TestWithParam<int> {};

// Randomly perturbed sphere (amplitude 0.05 um, ~13% of an edge).
TEST_P(TermForces, MatchFiniteDifferencesOnPerturbedSphere) {
  const auto st = make_setup(600);
  const auto terms = all_terms(st);
  const Points x = test::perturbed(st.s.x, 0.05, 1234u + GetParam());
  check_fd(*terms[GetParam()], x, "perturbed sphere");
}

// Oblate start shape: its faces are nearly flat (dihedral angles ~1e-3 rad).
TEST_P(TermForces, MatchFiniteDifferencesNearFlat) {
  const auto st = make_setup(600);
  const auto terms = all_terms(st);
  Points x = st.s.x;
  x.row(2) *= 0.05;
  x = test::perturbed(x, 1e-4, 99u);
  check_fd(*terms[GetParam()], x, "near-flat disc");
}

std::string term_name(const ::testing::TestParamInfo<int>& info) {
  static const char* names[] = {"stretching", "published_bending", "helfrich_bending",
                                "local_area", "global_area", "volume"};
  return names[info.param];
}
INSTANTIATE_TEST_SUITE_P(AllTerms, TermForces, ::testing::Range(0, 6), term_name);

TEST(ReferenceEnergies, ExactlyZeroOnReferenceMesh) {
  const auto st = make_setup();
  const auto m = MembraneModuli::defaults();
  EXPECT_EQ(make_stretching(st.topo, {m.K_S, st.ref.spring_length})->energy(st.s.x), 0.0);
  EXPECT_EQ(make_local_area(st.topo, {m.K_a, st.ref.triangle_area})->energy(st.s.x), 0.0);
  EXPECT_EQ(make_global_area(st.topo, {m.K_A, st.ref.A0})->energy(st.s.x), 0.0);
  // V0 is 0.6 of the sphere's volume; with reduced volume 1 the volume term is zero there.
  const auto ref1 = MembraneReference::from_sphere(*st.topo, st.s.x, 1.0);
  EXPECT_EQ(make_volume(st.topo, {m.K_V, ref1.V0})->energy(st.s.x), 0.0);
  // published bending with theta0 = rest angles, and E_b/K_b, vanish at the reference
  const auto th = hinge_angles(*st.topo, st.s.x);
  EXPECT_EQ(make_published_bending(st.topo, {m.K_B, th})->energy(st.s.x), 0.0);
  EXPECT_EQ(normalized_bending_energy(*st.topo, st.s.x, th), 0.0);
}

TEST(ReferenceState, MatchesModelValues) {
  const auto st = make_setup();
  EXPECT_NEAR(st.ref.A0, 120.37, 0.1);   // MODEL.md: ~120.37 um^2
  EXPECT_NEAR(st.ref.V0, 74.42, 0.1);    // MODEL.md: ~74.42 um^3
}

TEST(HelfrichKappa, TiedToKBOnDefaultSphere) {
  const double c = helfrich_kappa_per_KB();
  const auto st = make_setup();
  const double Ep = make_published_bending(st.topo, {0.1, {}})->energy(st.s.x);
  const double Eh = make_helfrich_bending(st.topo, {c * 0.1})->energy(st.s.x);
  EXPECT_NEAR(Ep, Eh, 1e-12 * Ep);
  // MODEL.md quotes c ~ 0.0316 um; the value depends on the mesh's edge-length spread.
  EXPECT_GT(c, 0.025);
  EXPECT_LT(c, 0.035);
  // Helfrich energy of a sphere is 8 pi kappa whatever its size
  EXPECT_NEAR(Eh / (c * 0.1), 8 * std::numbers::pi, 0.02 * 8 * std::numbers::pi);
}

class TotalForces : public ::testing::TestWithParam<BendingForm> {};

TEST_P(TotalForces, SumToZeroAndExertNoTorque) {
  const auto st = make_setup(600);
  auto mod = MembraneModuli::defaults();
  mod.bending = GetParam();
  const Membrane mem(st.topo, st.ref, mod);
  Points x = test::perturbed(st.s.x, 0.1, 7u);
  x.row(2) *= 0.7;
  x.colwise() += Eigen::Vector3d(5.0, -3.0, 2.0);  // away from the origin
  Points f(3, x.cols());
  mem.forces(x, f);
  const double fmax = f.colwise().norm().maxCoeff();
  const Eigen::Vector3d F = f.rowwise().sum();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  for (int i = 0; i < x.cols(); ++i) T += Eigen::Vector3d(x.col(i)).cross(Eigen::Vector3d(f.col(i)));
  EXPECT_LT(F.norm(), 1e-12 * fmax * x.cols());
  EXPECT_LT(T.norm(), 1e-11 * fmax * x.cols());
  // and the total matches finite differences too
  const Points ffd = test::fd_forces([&](const Points& y) { return mem.energy(y); }, x, 1e-5);
  EXPECT_LE(test::relative_force_error(f, ffd), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(BothForms, TotalForces,
                         ::testing::Values(BendingForm::published, BendingForm::helfrich),
                         [](const auto& i) { return to_string(i.param); });

TEST(Measures, ExtentsAndDeformationIndex) {
  const auto m = test::sphere(600);
  Points x = m.x;
  x.row(0) *= 2.0;  // ellipsoid 2:1:1
  EXPECT_NEAR(deformation_index(x, {1, 0, 0}, {0, 1, 0}), 2.0, 0.02);
  EXPECT_NEAR(capillary_deformation_index(x, {1, 0, 0}), 2.0, 0.02);
  EXPECT_NEAR(extent(x, {0, 0, 1}), 6.2, 0.05);
}

// The enclosed-volume centroid is the centroid of the solid, not the node mean: a sphere whose
// nodes are crowded toward one pole keeps its volume centroid at the centre.
TEST(Measures, VolumeCentroidIsTheSolidsNotTheNodeMean) {
  const auto m = test::sphere(600);
  Points x = m.x;
  for (long i = 0; i < x.cols(); ++i) {
    // move every node along the sphere toward +z (a map of the sphere onto itself)
    Eigen::Vector3d u = x.col(i).normalized();
    const double th = std::acos(std::clamp(u(2), -1.0, 1.0)), ph = std::atan2(u(1), u(0));
    const double th2 = 0.7 * th;  // polar angles compressed: nodes crowd toward +z
    x.col(i) = 3.1 * Eigen::Vector3d(std::sin(th2) * std::cos(ph), std::sin(th2) * std::sin(ph), std::cos(th2));
  }
  // the southern cap is now one big facetted patch; its solid is no longer a sphere, so compare
  // with the centroid computed independently by tetrahedra from a far-away apex
  const Eigen::Vector3d shift(40, -7, 3);
  Points y = x.colwise() + shift;
  const Eigen::Vector3d c = volume_centroid(m.topo, y) - shift;
  double V = 0;
  Eigen::Vector3d mom = Eigen::Vector3d::Zero();
  for (const auto& t : m.topo.triangles) {
    const Eigen::Vector3d a = x.col(t[0]), b = x.col(t[1]), d = x.col(t[2]);
    const double v = a.dot(b.cross(d)) / 6.0;  // tetrahedron with the origin
    V += v;
    mom += v * (a + b + d) / 4.0;
  }
  EXPECT_LT((c - mom / V).norm(), 1e-9);
  EXPECT_GT(centroid(x)(2) - c(2), 0.3);  // the node mean is pulled toward the crowded pole
  // on the undistorted sphere both sit at the centre (to the mesh's own asymmetry, 3e-7 um)
  EXPECT_LT(volume_centroid(m.topo, m.x).norm(), 1e-5);
}

// S5's shape measure on synthetic shapes of a sphere (R = 3.1 um) mapped by
// x' = x + beta (1 - r^2/R^2), r the distance from the x axis: the map is one-to-one, so the
// surface stays closed; beta = 0 is the sphere (rear convex), a large beta pushes the rear face
// forward at the axis (a parachute). The continuum value is
//   rear_depth = (-R + beta) - min_{0.8 R <= r <= R} (-sqrt(R^2 - r^2) + beta (1 - r^2/R^2)),
// the rear point on the axis being the rear pole (every beta here keeps it rearmost on the
// axis). The measure changes sign where the continuum one does (beta = 0.625 R).
TEST(Measures, RearDepthTellsAParachuteFromABullet) {
  const auto m = test::sphere(600);
  const double R = 3.1;
  const auto shape = [&](double beta, double stretch) {
    Points x = m.x;
    for (long i = 0; i < x.cols(); ++i) {
      const double r2 = x(1, i) * x(1, i) + x(2, i) * x(2, i);
      x(0, i) = stretch * x(0, i) + beta * (1 - r2 / (R * R));
    }
    return Points(x.colwise() + Eigen::Vector3d(20, -4, 2));  // away from the origin
  };
  const auto continuum = [&](double beta) {
    double lo = 1e300;
    for (int k = 0; k <= 2000; ++k) {
      const double r = R * (0.8 + 0.2 * k / 2000.0);
      lo = std::min(lo, -std::sqrt(std::max(0.0, R * R - r * r)) + beta * (1 - r * r / (R * R)));
    }
    return -R + beta - lo;
  };
  const Eigen::Vector3d flow(1, 0, 0);
  // the sphere: -0.4 R; the mesh's rim nodes sit at r a little above 0.8 R
  EXPECT_NEAR(rear_depth(m.topo, shape(0, 1), flow), -0.4 * R, 0.2);
  // a bullet (an ellipsoid 2:1:1 along the flow): rear convex, -0.8 R
  EXPECT_NEAR(rear_depth(m.topo, shape(0, 2), flow), -0.8 * R, 0.3);
  // a parachute: rear concave
  const double para = rear_depth(m.topo, shape(1.5 * R, 1), flow);
  EXPECT_GT(para, 1.0);
  EXPECT_NEAR(para, continuum(1.5 * R), 0.25);
  // flowing the other way the same parachute has a convex rear (its bulging front)
  EXPECT_LT(rear_depth(m.topo, shape(1.5 * R, 1), -flow), -1.0);
  // along the family: follows the continuum and changes sign between the same two betas
  double last = -1e300;
  for (double f : {0.0, 0.3, 0.5, 0.6, 0.65, 0.75, 1.0, 1.25, 1.5}) {
    const double d = rear_depth(m.topo, shape(f * R, 1), flow);
    EXPECT_NEAR(d, continuum(f * R), 0.25) << "beta = " << f << " R";
    EXPECT_GT(d, last) << "beta = " << f << " R";
    if (f <= 0.5) {
      EXPECT_LT(d, 0) << "beta = " << f << " R";
    }
    if (f >= 0.75) {
      EXPECT_GT(d, 0) << "beta = " << f << " R";
    }
    last = d;
  }
  // a banana (an ellipsoid 1:1:4 along z, bent by x' = x + 0.3 z^2 / um) has its centroid
  // outside the body: the line along y through it misses the surface
  Points banana = m.x;
  banana.row(2) *= 4.0;
  banana.row(0) += 0.3 * banana.row(2).array().square().matrix();
  EXPECT_TRUE(std::isnan(rear_depth(m.topo, banana, {0, 1, 0})));
}

// Passage limit: a sphere gives its own diameter; a spherocylinder of radius 1 and straight
// length 5 gives 2; the default quick cell gives about 2.7 um (issue #9: "about 2.6").
TEST(Measures, PassageLimitOfSpherocylinders) {
  const double pi = std::numbers::pi;
  // (a sphere is a double root: found to about sqrt(machine epsilon))
  EXPECT_NEAR(passage_limit_diameter(4 * pi * 4.0, 4.0 / 3.0 * pi * 8.0), 4.0, 1e-6);
  const double r = 1.0, L = 5.0;
  EXPECT_NEAR(passage_limit_diameter(2 * pi * r * L + 4 * pi * r * r, pi * r * r * L + 4.0 / 3.0 * pi * r * r * r), 2.0, 1e-9);
  EXPECT_THROW(passage_limit_diameter(1.0, 10.0), std::invalid_argument);
  // the quick preset's cell (600 nodes): A0 and its rest volume
  const auto rest = shapegen::default_rest_shape(600);
  const double d = passage_limit_diameter(rest.ref.A0, enclosed_volume(rest.topo, rest.rest));
  std::printf("passage limit of the 600-node rest shape: %.3f um\n", d);
  EXPECT_GT(d, 2.6);
  EXPECT_LT(d, 2.8);
}
