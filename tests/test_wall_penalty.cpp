// The wall penalty (flowsolver/wall_penalty.hpp) and its signed-distance table
// (wall_distance.hpp): the table of the S2 capillary's gmsh surface against the analytic profile
// (a surface of revolution: the distance is the one in the (x, r) half-plane), its gradient
// against the profile's normal, the forces against central differences of the penalty's
// potential, the turning depth of a particle thrown at a wall against energy conservation, and
// the candidates chosen at a list build.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "geometry.hpp"
#include "rbc/sph/particles.hpp"
#include "wall_penalty.hpp"

using namespace rbc;
using namespace rbc::flow;

namespace {

// The S2 capillary (SCENARIOS.md), its gmsh surface built as flowsolver builds it.
struct Capillary {
  CapillaryProfile prof{{57.2, 10.0, 10.0, 6.8, 3.2, 0.0, 30.0}};
  WallSurface surf = build_capillary_surface(prof, 0.5);
  SurfaceQuery query{surf};
  sph::Box box;
  Capillary() {
    box.lo = {0.0, -6.5, -6.5};
    box.hi = {57.2, 6.5, 6.5};
    box.periodic = {true, false, false};
  }
};

const Capillary& capillary() {
  static const Capillary c;
  return c;
}

// Signed distance to the analytic profile in the (x, r) half-plane (positive inside) and the
// normal there: the nearest of samples of the profile 1e-3 um apart, refined between its neighbours.
double profile_distance(const CapillaryProfile& prof, double x, double r, double* nx, double* nr) {
  double best = 1e300, bx = 0, br = 0;
  const double L = prof.params().length;
  for (double u = std::max(0.0, x - 3.0); u <= std::min(L, x + 3.0); u += 1e-3) {
    const double d = std::hypot(x - u, r - prof.radius(u));
    if (d < best) best = d, bx = u, br = prof.radius(u);
  }
  // refined between the neighbouring samples (ternary search on the distance)
  double lo = std::max(0.0, bx - 1e-3), hi = std::min(L, bx + 1e-3);
  auto dist = [&](double u) { return std::hypot(x - u, r - prof.radius(u)); };
  for (int it = 0; it < 100; ++it) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    (dist(m1) < dist(m2) ? hi : lo) = dist(m1) < dist(m2) ? m2 : m1;
  }
  bx = 0.5 * (lo + hi), br = prof.radius(bx), best = dist(bx);
  const double sign = r < prof.radius(x) ? 1.0 : -1.0;
  if (nx) *nx = sign * (x - bx) / best, *nr = sign * (r - br) / best;
  return sign * best;
}

}  // namespace

TEST(WallDistance, CapillaryTableMatchesTheProfile) {
  const auto& c = capillary();
  const double g = 0.25, band = 1.2;
  const auto t0 = std::chrono::steady_clock::now();
  const WallDistance w = WallDistance::from_surface(c.query, c.box, g, band);
  std::printf("table: %zu nodes, %.2f s\n", w.nodes(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(1.0, 56.0), ut(0, 2 * M_PI), us(-0.5, 0.5);
  double worst = 0, worst_normal = 0;
  int n = 0;
  while (n < 400) {
    const double x = ux(rng), th = ut(rng), r = c.prof.radius(x) - us(rng);
    const double y = r * std::cos(th), z = r * std::sin(th);
    double gr[3], nx, nr;
    const double s = w.eval(x, y, z, gr);
    const double ref = profile_distance(c.prof, x, r, &nx, &nr);
    worst = std::max(worst, std::abs(s - ref));
    // grad s against the profile's normal (into the fluid), in 3D
    const double n3[3] = {nx, nr * std::cos(th), nr * std::sin(th)};
    const double gn = std::sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]);
    const double cosang = (gr[0] * n3[0] + gr[1] * n3[1] + gr[2] * n3[2]) / gn;
    worst_normal = std::max(worst_normal, std::acos(std::min(1.0, cosang)));
    ++n;
  }
  std::printf("worst |s - s_profile| %.4f um, worst normal angle %.2f deg\n", worst, worst_normal * 180 / M_PI);
  // gmsh's facets (element size 0.5 um on radii down to 3.4 um) and the trilinear table at 0.25 um
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(worst_normal * 180 / M_PI, 12.0);
  // beyond the band: +band on both sides (far from the wall)
  EXPECT_FLOAT_EQ(w.eval(30.0, 0.0, 0.0, nullptr), static_cast<float>(band));  // the axis at the neck, 3.4 um in
  EXPECT_FLOAT_EQ(w.eval(10.0, 6.5, 6.5, nullptr), static_cast<float>(band));  // a box corner, outside
}

// The analytic distance of the capillary against the dense polyline through its profile.
TEST(WallDistance, CapillaryProfileIsExact) {
  const auto& c = capillary();
  const WallDistance w = WallDistance::from_profile(c.prof);
  std::mt19937 rng(5);
  // within 0.5 um of the wall, away from the medial axis (where the nearest point jumps)
  std::uniform_real_distribution<double> ux(0.5, 56.7), ut(0, 2 * M_PI), us(-0.5, 0.5);
  double worst = 0, worst_grad = 0;
  for (int n = 0; n < 2000; ++n) {
    const double x = ux(rng), th = ut(rng), r = c.prof.radius(x) - us(rng);
    double gr[3], nx, nr;
    const double s = w.eval(x, r * std::cos(th), r * std::sin(th), gr);
    const double ref = profile_distance(c.prof, x, r, &nx, &nr);
    worst = std::max(worst, std::abs(s - ref));
    const double n3[3] = {nx, nr * std::cos(th), nr * std::sin(th)};
    if (std::abs(ref) > 1e-3)
      for (int a = 0; a < 3; ++a) worst_grad = std::max(worst_grad, std::abs(gr[a] - n3[a]));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_grad, 1e-6);
  EXPECT_NEAR(w.eval(30.0, 0.0, 3.0, nullptr), 0.4, 1e-12);   // the neck (d_c 6.8)
  EXPECT_NEAR(w.eval(5.0, 0.0, -5.5, nullptr), -0.5, 1e-12);  // beyond the inlet's straight wall (d_i 10)
}

TEST(WallDistance, PlatesAreExact) {
  const WallDistance w = WallDistance::plates(5.0);
  double g[3];
  EXPECT_DOUBLE_EQ(w.eval(1.0, 4.75, -2.0, g), 0.25);
  EXPECT_DOUBLE_EQ(g[1], -1.0);
  EXPECT_DOUBLE_EQ(w.eval(1.0, -5.5, 3.0, g), -0.5);
  EXPECT_DOUBLE_EQ(g[1], 1.0);
  EXPECT_DOUBLE_EQ(g[0], 0.0);
  EXPECT_DOUBLE_EQ(g[2], 0.0);
}

// f = -m grad U(s(x)) against central differences of U(s(x)) (the capillary's analytic s).
TEST(WallPenalty, ForcesAreTheGradientOfItsPotential) {
  const auto& c = capillary();
  const double dp = 0.5, k = 0.2 * 10.52 * 10.52 / dp, delta = 0.25 * dp;
  const WallDistance dist = WallDistance::from_profile(c.prof);
  WallPenalty pen(dist, k, delta, 0.1);
  sph::ParticleSet p;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(2.0, 55.0), ut(0, 2 * M_PI), us(-0.3, 0.2);
  for (int i = 0; i < 300; ++i) {
    const double x = ux(rng), th = ut(rng), r = c.prof.radius(x) - us(rng);
    p.add(x, r * std::cos(th), r * std::sin(th), i % 3 == 0 ? sph::Species::membrane : sph::Species::plasma, 0.13, 1.025);
  }
  p.add(30.0, 0.0, 0.0, sph::Species::plasma, 0.13, 1.025);  // far from the wall: no force
  p.add(30.0, 3.5, 0.0, sph::Species::wall, 0.13, 1.025);    // walls are not pushed
  pen.rebuild(p);
  size_t near = 0;  // the candidates: fluid particles within the margin of the surface or beyond it
  for (size_t i = 0; i < 300; ++i) near += pen.distance().eval(p.x[i], p.y[i], p.z[i], nullptr) < 0.1;
  EXPECT_EQ(pen.candidates(), near);
  pen.add_forces(p);
  const double e = 1e-6;
  double worst = 0, largest = 0;
  int pushed = 0;
  for (size_t i = 0; i < 300; ++i) {
    const double X[3] = {p.x[i], p.y[i], p.z[i]}, F[3] = {p.fx[i], p.fy[i], p.fz[i]};
    for (int a = 0; a < 3; ++a) {
      double xp[3] = {X[0], X[1], X[2]}, xm[3] = {X[0], X[1], X[2]};
      xp[a] += e;
      xm[a] -= e;
      const double Up = pen.potential(pen.distance().eval(xp[0], xp[1], xp[2], nullptr));
      const double Um = pen.potential(pen.distance().eval(xm[0], xm[1], xm[2], nullptr));
      worst = std::max(worst, std::abs(F[a] + p.m[i] * (Up - Um) / (2 * e)));
      largest = std::max(largest, std::abs(F[a]));
    }
    pushed += (F[0] != 0 || F[1] != 0 || F[2] != 0);
  }
  EXPECT_GT(pushed, 120);  // the points beyond the surface (3/5 of them)
  EXPECT_LT(worst, 1e-6 * largest);
  EXPECT_EQ(p.fx[300], 0.0);
  EXPECT_EQ(p.fy[301], 0.0);
  // a second call adds again (the run loop resets the forces every step)
  const double f0 = p.fy[0];
  pen.add_forces(p);
  EXPECT_DOUBLE_EQ(p.fy[0], 2 * f0);
}

// A particle thrown at a plate turns where its kinetic energy is spent: U(s*) = v^2 / 2, i.e.
// s* = -delta (3 v^2 / (2 k delta))^(1/3) (velocity Verlet with a small step), and leaves at the
// speed it came; on the fluid side it feels nothing.
TEST(WallPenalty, TurningDepthFollowsEnergyConservation) {
  const double dp = 0.5, c = 10.0, k = 0.2 * c * c / dp, delta = 0.25 * dp;
  const WallDistance plates = WallDistance::plates(5.0);
  const WallPenalty pen(plates, k, delta, 0.0);
  EXPECT_EQ(pen.acceleration(1e-9), 0.0);
  EXPECT_EQ(pen.potential(0.3), 0.0);
  EXPECT_DOUBLE_EQ(pen.acceleration(-delta), k);
  for (double v : {0.1, 1.0, 4.0}) {
    double y = 5.0 - 0.1, vy = v, smin = 1e300;
    const double dt = 1e-5;
    auto acc = [&](double yy) {
      double g[3];
      const double s = pen.distance().eval(0, yy, 0, g);
      return pen.acceleration(s) * g[1];
    };
    double a = acc(y);
    for (int i = 0; i < 400000 && !(vy < 0 && y < 4.9); ++i) {
      vy += 0.5 * dt * a;
      y += dt * vy;
      a = acc(y);
      vy += 0.5 * dt * a;
      smin = std::min(smin, 5.0 - y);
    }
    const double sstar = -delta * std::cbrt(1.5 * v * v / (k * delta));
    EXPECT_NEAR(smin, sstar, 1e-3 * std::abs(sstar)) << "v = " << v;
    EXPECT_NEAR(vy, -v, 1e-4 * v) << "v = " << v;
  }
}
