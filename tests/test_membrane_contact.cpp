// The membrane-surface contact (issue #9; flowsolver/membrane_contact.hpp): the nearest point
// of a triangle against a brute-force search, the forces against finite differences of the
// contact potential (particles and membrane nodes), momentum and angular momentum, the
// coverage of a triangle's middle, and a second call that does not add the forces twice.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cells.hpp"
#include "membrane_contact.hpp"
#include "rbc/mesh.hpp"
#include "rbc/sph/neighbours.hpp"
#include "rbc/sph/particles.hpp"

using namespace rbc;
using namespace rbc::sph;
using V3 = Eigen::Vector3d;

namespace {

// Brute force: the nearest of a fine barycentric grid of points of the triangle.
double grid_distance(const V3& p, const V3& a, const V3& b, const V3& c, int n) {
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      best = std::min(best, (p - ((1 - u - v) * a + u * b + v * c)).norm());
    }
  return best;
}

}  // namespace

TEST(MembraneContact, NearestPointOfATriangleAgainstBruteForce) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto rnd = [&] { return V3(u(gen), u(gen), u(gen)); };
  int regions[3] = {0, 0, 0};  // the nearest point at a corner, on an edge, inside
  for (int k = 0; k < 2000; ++k) {
    const V3 a = rnd(), b = rnd(), c = rnd(), p = 1.5 * rnd();
    const flow::NearestPoint np = flow::nearest_on_triangle(p, a, b, c);
    const double d = (p - np.q).norm();
    // the weights are barycentric and give q
    EXPECT_NEAR(np.w[0] + np.w[1] + np.w[2], 1.0, 1e-12);
    for (double w : np.w) EXPECT_GE(w, -1e-12);
    EXPECT_LT((np.w[0] * a + np.w[1] * b + np.w[2] * c - np.q).norm(), 1e-12);
    // no point of the triangle is nearer (the grid's spacing bounds how much nearer it can seem)
    const double h = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / 200;
    const double g = grid_distance(p, a, b, c, 200);
    EXPECT_LE(d, g + 1e-12) << "case " << k;
    EXPECT_GE(d, g - h) << "case " << k;
    const int zeros = (np.w[0] == 0) + (np.w[1] == 0) + (np.w[2] == 0);
    ++regions[zeros == 2 ? 0 : zeros == 1 ? 1 : 2];
  }
  for (int r : regions) EXPECT_GT(r, 100);  // every kind of region was met
  // a degenerate triangle (all corners on a line) gives its nearest corner
  const flow::NearestPoint np = flow::nearest_on_triangle(V3(0, 1, 0), V3(0, 0, 0), V3(1, 0, 0), V3(2, 0, 0));
  EXPECT_TRUE(std::isfinite(np.q.norm()));
}

namespace {

// One spherical membrane of 162 nodes across the periodic boundary x = 0 of a 20 um box (radius
// 2 um: edges ~0.6 um, the longest 0.8 um, a triangle's middle ~0.35 um from its corners; 3.5
// um: the longest 1.4 um, as stretched as a cell entering the S2 constriction, 1.26 um; 6 um:
// 2.4 um, beyond the neighbour lists' reach at dp 0.5, as a tongue pushed into a 2.5 um neck), with plasma particles
// just outside it and cytoplasm particles just inside, each within the contact range of the
// surface, many of them over the middle of a triangle.
struct Scene {
  static constexpr double dp = 0.5, h = 0.65, rc = 0.25, skin = 0.1, k = 3.0;
  static constexpr double m_node = 0.05, m_fluid = 0.125;
  Box box;
  ParticleSet p;
  std::unique_ptr<flow::Cells> cells;
  std::vector<size_t> fluid;  // indices of the plasma and cytoplasm particles
  int nodes = 0;

  explicit Scene(double radius = 2.0) {
    box.lo = {0, 0, 0};
    box.hi = {20, 20, 20};
    box.periodic = {true, true, true};
    const SurfaceMesh s = make_sphere_mesh(162, radius);
    MembraneFileData f;
    f.topo = s.topo;
    f.rest = s.x;
    f.sphere = s.x;
    f.ref = MembraneReference::from_sphere(s.topo, s.x, 1.0);
    f.moduli = MembraneModuli::defaults();
    f.radius = radius;
    f.reduced_volume = 1.0;
    cells = std::make_unique<flow::Cells>(f, std::vector<flow::CellPlacement>{{V3(0.3, 10, 10), V3(1, 0, 0), 1.0}});
    const Points x = (s.x.colwise() + V3(0.3, 10, 10)).eval();
    nodes = static_cast<int>(x.cols());
    std::vector<std::int64_t> ids;
    for (int n = 0; n < nodes; ++n) {
      p.add(box.wrap_position(0, x(0, n)), x(1, n), x(2, n), Species::membrane, m_node, 1.098);
      p.cell.back() = 0;
      ids.push_back(p.id.back());
    }
    cells->set_node_ids({ids});
    std::mt19937 gen(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int q = 0; q < 60; ++q) {
      const auto& t = s.topo.triangles[static_cast<size_t>(q * 5)];
      const V3 a = x.col(t[0]), b = x.col(t[1]), c = x.col(t[2]);
      // every other particle over the middle of its triangle, the rest anywhere on it
      double wa = 1.0 / 3, wb = 1.0 / 3;
      if (q % 2) {
        wa = u(gen);
        wb = (1 - wa) * u(gen);
      }
      const V3 n = (b - a).cross(c - a).normalized();
      const bool out = q % 3 != 0;
      const double d = (0.2 + 0.7 * u(gen)) * rc;
      const V3 y = wa * a + wb * b + (1 - wa - wb) * c + (out ? d : -d) * n;
      p.add(box.wrap_position(0, y(0)), y(1), y(2), out ? Species::plasma : Species::cytoplasm, m_fluid, 1.025);
      p.cell.back() = out ? -1 : 0;
      fluid.push_back(p.size() - 1);
    }
    cells->reindex(p);
  }

  // The contact's candidates from the current positions (as after a list build).
  flow::MembraneContact build() {
    p.x0 = p.x;
    p.y0 = p.y;
    p.z0 = p.z;
    flow::MembraneContact mc(*cells, box, k, rc, skin);
    mc.rebuild(p);
    return mc;
  }

  // The corners of triangle t as one piece (across the periodic seam: each corner's image
  // nearest the first), that piece's image nearest the point x.
  std::array<V3, 3> triangle(const Triangle& t, const V3& x) const {
    const auto pos = [&](int n) { return V3(p.x[size_t(n)], p.y[size_t(n)], p.z[size_t(n)]); };
    const V3 a = pos(t[0]);
    std::array<V3, 3> T;
    for (int k = 0; k < 3; ++k) {
      T[size_t(k)] = pos(t[size_t(k)]);
      T[size_t(k)](0) = a(0) + box.wrap_delta(0, T[size_t(k)](0) - a(0));
    }
    const double shift = box.wrap_delta(0, a(0) - x(0)) - (a(0) - x(0));
    for (auto& c : T) c(0) += shift;
    return T;
  }

  // The contact potential, brute force over every triangle: sum over the fluid particles of
  // k m_i m_node rc / 3 (1 - d / rc)^3 for d < rc (its derivative in d is the force law).
  double energy() const {
    const auto& topo = cells->file().topo;
    double e = 0;
    for (size_t i : fluid) {
      const V3 xi(p.x[i], p.y[i], p.z[i]);
      double d = 1e300;
      for (const auto& t : topo.triangles) {
        const auto T = triangle(t, xi);
        d = std::min(d, (xi - flow::nearest_on_triangle(xi, T[0], T[1], T[2]).q).norm());
      }
      if (d < rc) e += k * p.m[i] * m_node * rc / 3 * std::pow(1 - d / rc, 3);
    }
    return e;
  }
};

}  // namespace

class ContactRadius : public ::testing::TestWithParam<double> {};
INSTANTIATE_TEST_SUITE_P(MembraneContact, ContactRadius, ::testing::Values(2.0, 3.5, 6.0));

TEST_P(ContactRadius, ForcesAreMinusTheGradientOfThePotential) {
  Scene s(GetParam());
  auto mc = s.build();
  std::printf("radius %.1f um: longest edge %.3f um, %zu candidates\n", GetParam(), mc.stats().max_edge, mc.stats().candidates);
  mc.add_forces(s.p);
  EXPECT_EQ(mc.stats().active, s.fluid.size());  // every particle is in range of the surface
  // against central differences of the potential, for the fluid particles and every node
  const double eps = 1e-6;
  double worst = 0, scale = 0;
  const auto check = [&](size_t i) {
    double* X[3] = {&s.p.x[i], &s.p.y[i], &s.p.z[i]};
    const double got[3] = {s.p.fx[i], s.p.fy[i], s.p.fz[i]};
    for (int a = 0; a < 3; ++a) {
      const double x0 = *X[a];
      *X[a] = x0 + eps;
      const double ep = s.energy();
      *X[a] = x0 - eps;
      const double em = s.energy();
      *X[a] = x0;
      const double ref = -(ep - em) / (2 * eps);
      worst = std::max(worst, std::abs(got[a] - ref));
      scale = std::max(scale, std::abs(ref));
    }
  };
  for (size_t i : s.fluid) check(i);
  for (int n = 0; n < s.nodes; ++n) check(static_cast<size_t>(n));
  std::printf("contact forces: largest %.4e, largest difference from -dU/dx %.3e\n", scale, worst);
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(worst, 1e-6 * scale);
  // momentum and angular momentum (about the cell's centre, positions unwrapped)
  V3 P = V3::Zero(), Lm = V3::Zero();
  for (size_t i = 0; i < s.p.size(); ++i) {
    const V3 r(s.box.wrap_delta(0, s.p.x[i] - 0.3), s.p.y[i] - 10, s.p.z[i] - 10);
    const V3 F(s.p.fx[i], s.p.fy[i], s.p.fz[i]);
    P += F;
    Lm += r.cross(F);
  }
  EXPECT_LT(P.norm(), 1e-12 * scale * s.p.size());
  EXPECT_LT(Lm.norm(), 1e-12 * scale * s.p.size());
}

TEST(MembraneContact, CoversTheMiddleOfATriangleAndIsNotAddedTwice) {
  Scene s;
  auto mc = s.build();
  mc.add_forces(s.p);
  const auto& topo = s.cells->file().topo;
  int middles = 0;
  for (size_t q = 0; q < s.fluid.size(); q += 2) {  // the particles over a triangle's middle
    const size_t i = s.fluid[q];
    const auto& t = topo.triangles[q * 5];
    const V3 xi(s.p.x[i], s.p.y[i], s.p.z[i]);
    const auto T = s.triangle(t, xi);
    double dnode = 1e300;
    for (const V3& c : T) dnode = std::min(dnode, (c - xi).norm());
    // every node is beyond the range, so a node contact would not act; the surface's does, with
    // the law's magnitude at the distance to the face
    const double d = (xi - flow::nearest_on_triangle(xi, T[0], T[1], T[2]).q).norm();
    if (dnode <= Scene::rc) continue;
    ++middles;
    const double F = V3(s.p.fx[i], s.p.fy[i], s.p.fz[i]).norm();
    EXPECT_NEAR(F, Scene::k * Scene::m_fluid * Scene::m_node * std::pow(1 - d / Scene::rc, 2), 1e-12) << "particle " << i;
  }
  EXPECT_GT(middles, 20);
  // a second evaluation of the same state gives the same forces (the fluid's are reset, the
  // nodes' are the caller's to set first)
  std::vector<double> fx(s.p.fx.begin() + s.nodes, s.p.fx.end());
  mc.add_forces(s.p);
  for (size_t k = 0; k < fx.size(); ++k) EXPECT_EQ(s.p.fx[static_cast<size_t>(s.nodes) + k], fx[k]);
  // beyond the range nothing acts: every fluid particle moved out to 1.5 r_c along its force
  for (size_t i : s.fluid) {
    const V3 F(s.p.fx[i], s.p.fy[i], s.p.fz[i]);
    const V3 y = V3(s.p.x[i], s.p.y[i], s.p.z[i]) + 1.5 * Scene::rc * F.normalized();
    s.p.x[i] = s.box.wrap_position(0, y(0));
    s.p.y[i] = y(1);
    s.p.z[i] = y(2);
  }
  auto mc2 = s.build();
  mc2.add_forces(s.p);
  EXPECT_EQ(mc2.stats().active, 0u);
  for (size_t i : s.fluid) EXPECT_EQ(s.p.fx[i], 0.0);
}
