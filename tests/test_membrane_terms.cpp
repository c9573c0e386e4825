// Every membrane term's analytic forces against central finite differences of its energy,
// reference energies, momentum and angular-momentum conservation of the membrane forces.
#include <gtest/gtest.h>

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "rbc/geometry.hpp"
#include "rbc/measures.hpp"
#include "rbc/h5.hpp"
#include "rbc/membrane.hpp"
#include "rbc/membrane_file.hpp"
#include "rbc/membrane_viscosity.hpp"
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

// Returns the relative force error (max over nodes |F - F_FD| / max |F|).
double check_fd(const MembraneTerm& term, const Points& x, const std::string& what) {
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
  return err;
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

// ---- WLC-POW in-plane springs (issue #31, item 1; rbc/wlc_pow.hpp) ----------------------

namespace {

constexpr double kMu0 = 6.3e-3;  // nN/um = 6.3 uN/m (MODEL.md section 6)

// The physiological springs on the setup's reference: p from mu0 and the mean l0.
WlcPowParams wlc_params(const Setup& st, double mu0 = kMu0) {
  const double kBT = thermal_energy(310.0);
  return {kBT, wlc_pow_persistence_length(mu0, kBT, mean_spring_length(st.ref.spring_length)),
          st.ref.spring_length};
}

// Every spring of the reference stretched by the factor s (a scaled sphere).
Points scaled(const Points& x, double s) { return s * x; }

}  // namespace

// One spring's energy against the closed form, its tension against the formula of the issue,
// tension = dU/dl and stiffness = df/dl by central differences, and f(l0) = 0.
TEST(WlcPow, OneSpringLawMatchesTheFormulas) {
  const double kBT = thermal_energy(310.0), p = 3e-3, l0 = 0.38;
  EXPECT_NEAR(kBT, 4.28e-6, 0.01e-6);  // 4.28e-21 J in nN um
  const WlcPowSpring s(kBT, p, l0);
  const double lmax = 2.2 * l0, x0 = 1 / 2.2;
  EXPECT_DOUBLE_EQ(s.l_max, lmax);
  EXPECT_NEAR(s.k_p, kBT / p * (1 / (4 * (1 - x0) * (1 - x0)) - 0.25 + x0) * l0 * l0, 1e-15);
  EXPECT_LT(std::abs(s.tension(l0)), 1e-14 * kBT / p) << "f(l0) = 0: stress-free";
  double worst_e = 0, worst_f = 0, worst_k = 0;
  for (double x : {0.1, 0.3, 1 / 2.2, 0.6, 0.8, 0.9, 0.94}) {
    const double l = x * lmax;
    const double U = kBT * lmax / (4 * p) * (3 * x * x - 2 * x * x * x) / (1 - x) + s.k_p / l;
    const double f = kBT / p * (1 / (4 * (1 - x) * (1 - x)) - 0.25 + x) - s.k_p / (l * l);
    worst_e = std::max(worst_e, std::abs(s.energy(l) - U) / std::abs(U));
    EXPECT_NEAR(s.tension(l), f, 1e-12 * (std::abs(f) + kBT / p)) << "x = " << x;
    const double h = 1e-6 * l0;
    const double fd = (s.energy(l + h) - s.energy(l - h)) / (2 * h);
    const double kd = (s.tension(l + h) - s.tension(l - h)) / (2 * h);
    worst_f = std::max(worst_f, std::abs(fd - f) / (std::abs(f) + kBT / p));
    worst_k = std::max(worst_k, std::abs(kd - s.stiffness(l)) / s.stiffness(l));
  }
  std::printf("one spring: energy vs closed form %.2g, tension vs dU/dl (FD) %.2g, stiffness vs df/dl (FD) %.2g\n",
              worst_e, worst_f, worst_k);
  EXPECT_LT(worst_e, 1e-13);
  EXPECT_LT(worst_f, 1e-7);
  EXPECT_LT(worst_k, 1e-6);
  // repulsive under compression, attractive under extension
  EXPECT_LT(s.tension(0.8 * l0), 0);
  EXPECT_GT(s.tension(1.2 * l0), 0);
}

// The shear-modulus relation: sqrt(3) f'(l0) / 4 is Fedosov 2010's expression (with k_p such
// that f(l0) = 0), and p from mu0 inverts it.
TEST(WlcPow, ShearModulusIsFedosovsRelation) {
  const double kBT = thermal_energy(310.0);
  for (double l0 : {0.3, 0.38, 0.5}) {
    for (double p : {1e-3, 3e-3, 1e-2}) {
      const double a = wlc_pow_shear_modulus(kBT, p, l0), b = wlc_pow_shear_modulus_fedosov(kBT, p, l0);
      EXPECT_NEAR(a / b, 1.0, 1e-13) << "l0 " << l0 << " p " << p;
    }
    const double p = wlc_pow_persistence_length(kMu0, kBT, l0);
    EXPECT_NEAR(wlc_pow_shear_modulus(kBT, p, l0) / kMu0, 1.0, 1e-14);
  }
  const auto st = make_setup(954);
  const double lbar = mean_spring_length(st.ref.spring_length);
  const double p = wlc_pow_persistence_length(kMu0, kBT, lbar);
  std::printf("954 nodes: mean l0 %.5f um, p = %.5g um (%.4g nm) for mu0 = 6.3 uN/m at 310 K\n", lbar, p, p * 1e3);
  EXPECT_GT(p, 1e-3);  // a few nm
  EXPECT_LT(p, 1e-2);
  EXPECT_THROW(wlc_pow_persistence_length(0.0, kBT, lbar), std::invalid_argument);
}

// Energy zero and forces zero on the reference (f(l0) = 0 on every spring); energy = the sum of
// the springs' energies.
TEST(WlcPow, StressFreeOnTheReference) {
  const auto st = make_setup(600);
  const auto P = wlc_params(st);
  const auto term = make_wlc_pow(st.topo, P);
  EXPECT_EQ(term->name(), "stretching");
  EXPECT_EQ(term->energy(st.s.x), 0.0);
  Points f = Points::Zero(3, st.s.x.cols());
  EXPECT_EQ(term->add_forces(st.s.x, f), 0.0);
  const double scale = P.kBT / P.persistence_length;  // the tension scale
  EXPECT_LT(f.colwise().norm().maxCoeff(), 1e-12 * scale);
  // a uniformly stretched sphere: the energy is the springs' closed forms summed
  const Points y = scaled(st.s.x, 1.3);
  double E = 0;
  for (size_t e = 0; e < st.topo->edges.size(); ++e) {
    const WlcPowSpring s(P.kBT, P.persistence_length, P.rest_length[e]);
    E += s.energy(1.3 * P.rest_length[e]) - s.energy(P.rest_length[e]);
  }
  EXPECT_NEAR(term->energy(y), E, 1e-11 * E);
}

// Forces = -gradient (central differences) on the perturbed sphere, on a strongly stretched
// one (x up to ~0.75) and on one with springs beyond the cap (x > 0.95) and beyond l_max.
TEST(WlcPow, ForcesMatchFiniteDifferences) {
  const auto st = make_setup(600);
  const auto term = make_wlc_pow(st.topo, wlc_params(st));
  const double e1 = check_fd(*term, test::perturbed(st.s.x, 0.05, 1234u), "perturbed sphere");
  const Points stretched = test::perturbed(scaled(st.s.x, 1.5), 0.05, 77u);
  const double e2 = check_fd(*term, stretched, "sphere stretched 1.5x");
  const auto smax = wlc_pow_max_stretch(*st.topo, stretched, st.ref.spring_length);
  Points past = scaled(st.s.x, 2.2 * 0.97);
  past = test::perturbed(past, 0.05, 5u);
  const auto spast = wlc_pow_max_stretch(*st.topo, past, st.ref.spring_length);
  const double e3 = check_fd(*term, past, "sphere stretched past the cap");
  Points f = Points::Zero(3, past.cols());
  Points near_flat = st.s.x;
  near_flat.row(2) *= 0.05;
  near_flat = test::perturbed(near_flat, 1e-4, 99u);
  const double e4 = check_fd(*term, near_flat, "near-flat disc");
  std::printf("relative force error against central differences (h = 1e-5 um): perturbed %.2g, stretched 1.5x %.2g, "
              "past the cap %.2g, near-flat %.2g\n", e1, e2, e3, e4);
  std::printf("max x = l/l_max: perturbed-stretched %.3f (spring %zu), past the cap %.3f (spring %zu)\n", smax.x,
              smax.spring, spast.x, spast.spring);
  EXPECT_GT(smax.x, 0.6);
  EXPECT_GT(spast.x, 1.0);  // some springs beyond l_max: energy and forces finite
  EXPECT_TRUE(std::isfinite(term->add_forces(past, f)));
  EXPECT_TRUE(f.allFinite());
}

// The l_max guard: beyond x = kWlcPowCap the energy is the second-order Taylor expansion at
// the cap, so energy, tension and stiffness are continuous there, the tension keeps rising,
// and x >= 1 (where the WLC law is undefined) has a finite energy.
TEST(WlcPow, CapBeyondXCapIsContinuousAndFinite) {
  const double kBT = thermal_energy(310.0), p = 3e-3, l0 = 0.38;
  const WlcPowSpring s(kBT, p, l0);
  const double lc = kWlcPowCap * s.l_max, eps = 1e-9 * lc;
  EXPECT_NEAR(s.energy(lc + eps), s.energy(lc - eps), 1e-6 * std::abs(s.energy(lc)));
  EXPECT_NEAR(s.tension(lc + eps), s.tension(lc - eps), 1e-5 * s.tension(lc));
  EXPECT_NEAR(s.stiffness(lc + eps), s.stiffness(lc - eps), 1e-5 * s.stiffness(lc));
  // below the cap: the law itself
  EXPECT_EQ(s.tension(0.9 * s.l_max), s.raw_tension(0.9 * s.l_max));
  EXPECT_NEAR(s.tension(lc) / (kBT / p), 100.46, 0.01);
  double prev = s.tension(lc);
  for (double x : {0.96, 0.99, 1.0, 1.2, 2.0}) {
    const double l = x * s.l_max;
    EXPECT_TRUE(std::isfinite(s.energy(l))) << "x = " << x;
    EXPECT_GT(s.tension(l), prev) << "x = " << x;
    prev = s.tension(l);
    const double d = l - lc;
    EXPECT_NEAR(s.energy(l), s.raw_energy(lc) + s.raw_tension(lc) * d + 0.5 * s.raw_stiffness(lc) * d * d,
                1e-12 * s.energy(l));
  }
  // the diagnostic names the most stretched spring
  const auto st = make_setup(162);
  Points x = st.s.x;
  const auto [a, b] = st.topo->edges[17];
  x.col(b) = x.col(a) + 2.3 * (x.col(b) - x.col(a));  // spring 17 to 2.3 l0 > l_max
  const auto m = wlc_pow_max_stretch(*st.topo, x, st.ref.spring_length);
  EXPECT_EQ(m.spring, 17u);
  EXPECT_NEAR(m.x, 2.3 / 2.2, 1e-12);
  const auto term = make_wlc_pow(st.topo, wlc_params(st));
  Points f = Points::Zero(3, x.cols());
  EXPECT_TRUE(std::isfinite(term->add_forces(x, f)));
  EXPECT_TRUE(f.allFinite());
  EXPECT_GT(f.col(a).dot(x.col(b) - x.col(a)), 0);  // pulled back together
}

// Membrane with stretching = wlc-pow: the WLC-POW term in place of the harmonic one; the total
// forces sum to zero, exert no torque and match finite differences.
TEST(WlcPow, MembraneForcesSumToZeroAndExertNoTorque) {
  const auto st = make_setup(600);
  auto mod = MembraneModuli::defaults();
  mod.stretching = StretchingForm::wlc_pow;
  mod.mu0 = kMu0;
  const Membrane mem(st.topo, st.ref, mod);
  EXPECT_DOUBLE_EQ(mod.shear_modulus(), kMu0);
  Points x = test::perturbed(st.s.x, 0.1, 7u);
  x.row(2) *= 0.7;
  x.colwise() += Eigen::Vector3d(5.0, -3.0, 2.0);  // away from the origin
  EXPECT_NEAR(mem.energies(x).get("stretching"), make_wlc_pow(st.topo, wlc_params(st))->energy(x),
              1e-12 * mem.energies(x).get("stretching"));
  Points f(3, x.cols());
  mem.forces(x, f);
  const double fmax = f.colwise().norm().maxCoeff();
  const Eigen::Vector3d F = f.rowwise().sum();
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  for (int i = 0; i < x.cols(); ++i) T += Eigen::Vector3d(x.col(i)).cross(Eigen::Vector3d(f.col(i)));
  std::printf("wlc-pow membrane: |sum F| / max|F| = %.2g, |torque| / max|F| = %.2g um\n", F.norm() / fmax, T.norm() / fmax);
  EXPECT_LT(F.norm(), 1e-12 * fmax * x.cols());
  EXPECT_LT(T.norm(), 1e-11 * fmax * x.cols());
  const Points ffd = test::fd_forces([&](const Points& y) { return mem.energy(y); }, x, 1e-5);
  EXPECT_LE(test::relative_force_error(f, ffd), 1e-6);
  // and the WLC-POW term alone
  Points fs = Points::Zero(3, x.cols());
  make_wlc_pow(st.topo, wlc_params(st))->add_forces(x, fs);
  EXPECT_LT(fs.rowwise().sum().norm(), 1e-12 * fs.colwise().norm().maxCoeff() * x.cols());
  Eigen::Vector3d Ts = Eigen::Vector3d::Zero();
  for (int i = 0; i < x.cols(); ++i) Ts += Eigen::Vector3d(x.col(i)).cross(Eigen::Vector3d(fs.col(i)));
  EXPECT_LT(Ts.norm(), 1e-11 * fs.colwise().norm().maxCoeff() * x.cols());
}

TEST(WlcPow, StretchingFormNames) {
  EXPECT_EQ(parse_stretching_form("harmonic"), StretchingForm::harmonic);
  EXPECT_EQ(parse_stretching_form("wlc-pow"), StretchingForm::wlc_pow);
  EXPECT_EQ(to_string(StretchingForm::wlc_pow), "wlc-pow");
  try {
    parse_stretching_form("wlc");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("valid: harmonic, wlc-pow"), std::string::npos) << e.what();
  }
  EXPECT_EQ(MembraneModuli::defaults().stretching, StretchingForm::harmonic);  // the seed set
}

// The membrane file records the stretching form (issue #31, item 1): wlc-pow round trip
// (schema version 2), a file without the attribute (version 1, every file from before) reads
// as harmonic, and unknown or inconsistent values are refused, naming the choices.
TEST(WlcPow, MembraneFileRecordsTheStretchingForm) {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / ("rbc_test_wlc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto st = make_setup(162);
  MembraneFileData d;
  d.topo = *st.topo;
  d.sphere = st.s.x;
  d.rest = st.s.x;
  d.ref = st.ref;
  d.moduli = MembraneModuli::defaults();
  d.moduli.stretching = StretchingForm::wlc_pow;
  d.moduli.mu0 = kMu0;
  d.moduli.temperature = 300.0;
  d.radius = 3.1;
  d.reduced_volume = 0.6;
  d.energies = Membrane(st.topo, d.ref, d.moduli).energies(d.rest);
  d.program = "test";
  d.version = "v-test";
  const auto path = (dir / "wlc.h5").string();
  write_membrane_file(path, d);
  const auto r = read_membrane_file(path);
  EXPECT_EQ(r.moduli.stretching, StretchingForm::wlc_pow);
  EXPECT_DOUBLE_EQ(r.moduli.mu0, kMu0);
  EXPECT_EQ(r.moduli.temperature, 300.0);
  EXPECT_EQ(membrane_digest(r), membrane_digest(d));
  {
    const auto f = h5::File::open_read(path);
    EXPECT_EQ(f.attr_int("schema_version"), 2);
    const auto mod = f.group("moduli");
    EXPECT_EQ(mod.attr_string("stretching"), "wlc-pow");
    EXPECT_NEAR(mod.attr_double("persistence_length_um"),
                wlc_pow_persistence_length(kMu0, thermal_energy(300.0), mean_spring_length(d.ref.spring_length)),
                1e-15);
  }
  // the same membrane with harmonic springs: version 1, another digest, the digest of before
  MembraneFileData h = d;
  h.moduli.stretching = StretchingForm::harmonic;
  EXPECT_NE(membrane_digest(h), membrane_digest(d));
  MembraneFileData h2 = h;
  h2.moduli.mu0 = 1.0;  // ignored by harmonic springs: not in the digest (as before)
  EXPECT_EQ(membrane_digest(h2), membrane_digest(h));
  const auto hpath = (dir / "harmonic.h5").string();
  write_membrane_file(hpath, h);
  EXPECT_EQ(h5::File::open_read(hpath).attr_int("schema_version"), 1);
  EXPECT_EQ(read_membrane_file(hpath).moduli.stretching, StretchingForm::harmonic);
  // an old file: version 1 without the attribute
  {
    const hid_t f = H5Fopen(hpath.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t g = H5Gopen2(f, "moduli", H5P_DEFAULT);
    ASSERT_GE(H5Adelete(g, "stretching"), 0);
    H5Gclose(g);
    H5Fclose(f);
  }
  EXPECT_FALSE(h5::File::open_read(hpath).group("moduli").has_attr("stretching"));
  EXPECT_EQ(read_membrane_file(hpath).moduli.stretching, StretchingForm::harmonic);
  const auto expect_refused = [](const std::string& p, const std::string& part) {
    try {
      read_membrane_file(p);
      ADD_FAILURE() << "expected an error containing '" << part << "'";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  const auto set_attr = [](const std::string& p, const char* group, const char* name, auto value) {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (std::string(group) == "/") {
      h5::Location(f, p, "/").attr(name, value);
    } else {
      const hid_t g = H5Gopen2(f, group, H5P_DEFAULT);
      h5::Location(g, p, group).attr(name, value);
      H5Gclose(g);
    }
    H5Fclose(f);
  };
  // unknown value
  write_membrane_file(path, d);
  set_attr(path, "moduli", "stretching", std::string("kantor"));
  expect_refused(path, "unknown stretching form 'kantor'; valid: harmonic, wlc-pow");
  // version 2 without the attribute (hpath: the old file of above)
  set_attr(hpath, "/", "schema_version", std::int64_t{2});
  expect_refused(hpath, "'stretching' is missing");
  // wlc-pow in a version-1 file
  write_membrane_file(path, d);
  set_attr(path, "/", "schema_version", std::int64_t{1});
  expect_refused(path, "version 2 is required");
  // out-of-range mu0, and a version this program does not know
  write_membrane_file(path, d);
  set_attr(path, "moduli", "mu0_N_per_m", -1.0);
  expect_refused(path, "mu0_N_per_m");
  write_membrane_file(path, d);
  set_attr(path, "/", "schema_version", std::int64_t{3});
  expect_refused(path, "schema version 3");
  fs::remove_all(dir);
}

// ---- Membrane viscosity (issue #31, item 4; rbc/membrane_viscosity.hpp) -----------------

TEST(MembraneViscosity, GammasFromTheMembraneViscosity) {
  using namespace units;
  const double eta = 0.7e-7 * N * s / m;  // 0.7e-7 N s/m
  const auto g = membrane_viscosity_from_eta(eta);
  EXPECT_NEAR(g.gamma_C, g.gamma_T / 3, 1e-15 * g.gamma_T);
  EXPECT_NEAR(membrane_viscosity_eta(g) / eta, 1.0, 1e-14);
  EXPECT_NEAR(g.gamma_T, 12 * eta / (13 * std::sqrt(3.0)), 1e-12 * eta);
  EXPECT_THROW(membrane_viscosity_from_eta(-1.0), std::invalid_argument);
}

// One spring: the force on each node is -(gamma_T + gamma_C) times the relative velocity along
// the spring and -gamma_T times the part normal to it; so equal masses lose their relative
// velocity (never gain it), along and normal to the spring.
TEST(MembraneViscosity, OneSpringDampsRelativeVelocityAlongAndNormal) {
  const auto st = make_setup(162);
  const MembraneViscosityParams p{3.0, 1.0};
  const auto [a, b] = st.topo->edges[5];
  Points v = Points::Zero(3, st.s.x.cols());
  const Eigen::Vector3d e = (st.s.x.col(a) - st.s.x.col(b)).normalized();
  const Eigen::Vector3d n = e.unitOrthogonal();
  v.col(a) = 0.4 * e + 0.3 * n;  // relative velocity 0.4 along, 0.3 normal
  Points f = Points::Zero(3, v.cols());
  const double P = add_membrane_viscosity_forces(*st.topo, st.s.x, v, p, f);
  // only the springs at a see a relative velocity; their forces on a sum to f(a)
  Eigen::Vector3d fa = Eigen::Vector3d::Zero();
  double power = 0;
  for (const auto& [i, j] : st.topo->edges) {
    if (i != a && j != a) continue;
    const int o = i == a ? j : i;
    const Eigen::Vector3d eo = (st.s.x.col(a) - st.s.x.col(o)).normalized();
    const Eigen::Vector3d va = v.col(a);
    fa += -p.gamma_T * va - p.gamma_C * va.dot(eo) * eo;
    power += p.gamma_T * va.squaredNorm() + p.gamma_C * std::pow(va.dot(eo), 2);
  }
  EXPECT_LT((f.col(a) - fa).norm(), 1e-14);
  EXPECT_NEAR(P, power, 1e-13);
  EXPECT_NEAR(P, -(f.array() * v.array()).sum(), 1e-13);  // the power dissipated
  // the spring (a, b) alone, as a two-node system
  Topology two = *st.topo;
  two.edges = {Edge{a, b}};
  Points f2 = Points::Zero(3, v.cols());
  add_membrane_viscosity_forces(two, st.s.x, v, p, f2);
  const Eigen::Vector3d F = f2.col(a);
  EXPECT_NEAR(F.dot(e), -(p.gamma_T + p.gamma_C) * 0.4, 1e-14);
  EXPECT_NEAR(F.dot(n), -p.gamma_T * 0.3, 1e-14);
  EXPECT_LT((f2.col(a) + f2.col(b)).norm(), 1e-15);
  // equal masses m, explicit steps: the relative velocity decays along (rate 2 (gT + gC) / m)
  // and normal (2 gT / m) to the spring and never changes sign for dt below m / (2 (gT + gC))
  const double mass = 100.0, dt = 1.0;
  Points vv = v;
  for (int k = 0; k < 20; ++k) {
    Points fk = Points::Zero(3, v.cols());
    add_membrane_viscosity_forces(two, st.s.x, vv, p, fk);
    vv += dt / mass * fk;
  }
  const Eigen::Vector3d vr = vv.col(a) - vv.col(b);
  EXPECT_NEAR(vr.dot(e), 0.4 * std::pow(1 - 2 * (p.gamma_T + p.gamma_C) * dt / mass, 20), 1e-12);
  EXPECT_NEAR(vr.dot(n), 0.3 * std::pow(1 - 2 * p.gamma_T * dt / mass, 20), 1e-12);
  EXPECT_LT(vr.dot(e), 0.4 * 0.25);
  EXPECT_LT(vr.dot(n), 0.3 * 0.4);
  EXPECT_LT((vv.rowwise().sum() - v.rowwise().sum()).norm(), 1e-14);  // momentum
}

// On a whole membrane with random velocities: the forces sum to zero, dissipate power, and a
// rigid translation gives no force at all; a rigid rotation is damped only through gamma_T
// (the non-central part; with gamma_T = 0 it gives no force).
TEST(MembraneViscosity, MomentumConservedAndRigidTranslationFree) {
  const auto st = make_setup(600);
  const Points x = test::perturbed(st.s.x, 0.05, 11u);
  const auto p = membrane_viscosity_from_eta(50.0);  // 0.5e-7 N s/m
  const Points v = test::perturbed(Points::Zero(3, x.cols()), 0.2, 12u);
  Points f = Points::Zero(3, x.cols());
  const double P = add_membrane_viscosity_forces(*st.topo, x, v, p, f);
  const double fmax = f.colwise().norm().maxCoeff();
  EXPECT_GT(P, 0);
  EXPECT_NEAR(P, -(f.array() * v.array()).sum(), 1e-10 * P);
  EXPECT_LT(f.rowwise().sum().norm(), 1e-13 * fmax * x.cols());
  // rigid translation
  Points vt(3, x.cols());
  vt.colwise() = Eigen::Vector3d(0.3, -1.2, 0.5);
  Points ft = Points::Zero(3, x.cols());
  EXPECT_EQ(add_membrane_viscosity_forces(*st.topo, x, vt, p, ft), 0.0);
  EXPECT_EQ(ft.norm(), 0.0);
  // rigid rotation: the central part (gamma_C) gives nothing
  Points vr(3, x.cols());
  const Eigen::Vector3d w(0.1, 0.4, -0.2);
  for (int i = 0; i < x.cols(); ++i) vr.col(i) = w.cross(Eigen::Vector3d(x.col(i)));
  Points fc = Points::Zero(3, x.cols());
  add_membrane_viscosity_forces(*st.topo, x, vr, {0.0, p.gamma_C}, fc);
  EXPECT_LT(fc.colwise().norm().maxCoeff(), 1e-13 * p.gamma_C * vr.colwise().norm().maxCoeff());
  Points fT = Points::Zero(3, x.cols());
  EXPECT_GT(add_membrane_viscosity_forces(*st.topo, x, vr, {p.gamma_T, 0.0}, fT), 0.0);
}
