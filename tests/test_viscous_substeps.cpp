// The cytoplasm's excess viscosity in sub-steps (sph.viscosity_substeps, viscous_substeps.cpp):
// one sub-step is the explicit term exactly, the split is stable at a step the explicit term
// is not, a shear wave decays at the analytic rate as it does with the explicit term, and the
// exchange conserves momentum.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "rbc/sph/kernel.hpp"
#include "rbc/sph/particles.hpp"
#include "sph_solver.hpp"

using namespace rbc;
using namespace rbc::sph;

namespace {

constexpr double kRhoPl = 1.025, kRhoCyt = 1.05, kMuPl = 1.0, kMuCyt = 5.0;

flow::SphParams params(double dp, double c) {
  flow::SphParams p;
  p.dp = dp;
  p.h = 1.3 * dp;
  p.c = c;
  p.delta = 0.1;
  p.mixed_precision = false;
  p.species[int(Species::plasma)] = {kRhoPl, kMuPl, {0, 0, 0}};
  p.species[int(Species::cytoplasm)] = {kRhoCyt, kMuCyt, {0, 0, 0}};
  p.species[int(Species::membrane)] = {1.098, kMuPl, {0, 0, 0}};
  p.species[int(Species::wall)] = {kRhoPl, kMuPl, {0, 0, 0}};
  return p;
}

struct Box3 {
  ParticleSet p;
  Box box;
};

// A periodic nx x ny x nz lattice, positions jittered by `jitter` dp, velocities from `vel`;
// cytoplasm (cell 0) inside a sphere of radius `r_cyt` about the centre, plasma outside; with
// `wall_layers`, the lowest layers in y are walls at rest and y is not periodic.
template <class Vel>
Box3 lattice(double dp, int nx, int ny, int nz, double jitter, double r_cyt, Vel vel, int wall_layers = 0) {
  Box3 B;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-jitter * dp, jitter * dp);
  const double cx = 0.5 * nx * dp, cy = 0.5 * ny * dp, cz = 0.5 * nz * dp;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = (i + 0.5) * dp + u(gen), y = (j + 0.5) * dp + u(gen), z = (k + 0.5) * dp + u(gen);
        if (j < wall_layers) {
          B.p.add((i + 0.5) * dp, (j + 0.5) * dp, (k + 0.5) * dp, Species::wall, kRhoPl * dp * dp * dp, kRhoPl);
          continue;
        }
        const bool cyt = std::hypot(x - cx, y - cy, z - cz) < r_cyt;
        const double rho = cyt ? kRhoCyt : kRhoPl;
        B.p.add(x, y, z, cyt ? Species::cytoplasm : Species::plasma, rho * dp * dp * dp, rho);
        if (cyt) B.p.cell.back() = 0;
        const auto v = vel(x, y, z);
        B.p.vx.back() = v[0];
        B.p.vy.back() = v[1];
        B.p.vz.back() = v[2];
      }
  // no mean flow (the one mode that neither decays nor grows)
  std::array<double, 3> mv{0, 0, 0};
  size_t fluid = 0;
  for (size_t i = 0; i < B.p.size(); ++i)
    if (!B.p.is_wall(i)) mv[0] += B.p.vx[i], mv[1] += B.p.vy[i], mv[2] += B.p.vz[i], ++fluid;
  for (size_t i = 0; i < B.p.size(); ++i) {
    if (B.p.is_wall(i)) continue;
    B.p.vx[i] -= mv[0] / fluid;
    B.p.vy[i] -= mv[1] / fluid;
    B.p.vz[i] -= mv[2] / fluid;
  }
  B.box.lo = {0, 0, 0};
  B.box.hi = {nx * dp, ny * dp, nz * dp};
  B.box.periodic = {true, wall_layers == 0, true};
  return B;
}

double kinetic(const ParticleSet& p) {
  double e = 0;
  for (size_t i = 0; i < p.size(); ++i) e += p.m[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  return 0.5 * e;
}

std::array<double, 3> random_velocity(std::mt19937& gen, double sigma = 0.01) {
  std::normal_distribution<double> nd(0, sigma);
  return {nd(gen), nd(gen), nd(gen)};
}

}  // namespace

// With a step so short that one sub-step covers it, the split (the explicit part in the pair
// loop, the excess as (u - u0) / dt) gives the accelerations of the whole term in the pair loop,
// to O(dt a / v) = 1e-6 here; and the excess term is large against that tolerance. Without
// walls, and with three wall layers under the drop (its lowest particles within the support of
// the walls: the wall pairs' held mirrored velocities).
TEST(ViscousSubsteps, OneSubstepIsTheExplicitTerm) {
  const double dp = 0.5;
  for (int wall_layers : {0, 3}) {
    SCOPED_TRACE("wall layers " + std::to_string(wall_layers));
    const auto make = [&] {
      std::mt19937 gen(5);
      return lattice(dp, 10, 10, 10, 0.2, 1.8, [&](double, double, double) { return random_velocity(gen); },
                     wall_layers);
    };
    auto full = make(), split = make(), weak = make();
    auto prm = params(dp, 1.0);
    prm.force = 1e-7;  // dt = force sqrt(h / a_max): one sub-step
    flow::SphSolver s_full(full.p, full.box, prm);
    auto prm_split = prm;
    prm_split.mu_explicit = kMuPl;
    flow::SphSolver s_split(split.p, split.box, prm_split);
    auto prm_weak = prm;  // the cytoplasm at the plasma's viscosity: what the excess adds
    prm_weak.species[int(Species::cytoplasm)].mu = kMuPl;
    flow::SphSolver s_weak(weak.p, weak.box, prm_weak);
    s_full.initialize(false);
    s_split.initialize(false);
    s_weak.initialize(false);
    ASSERT_EQ(s_split.substep_steps, 1);
    EXPECT_EQ(s_split.substeps, 1) << "one sub-step at this dt";
    double amax = 0, dmax = 0, excess = 0, excess_wall = 0;
    for (size_t i = 0; i < full.p.size(); ++i) {
      ASSERT_EQ(full.p.id[i], split.p.id[i]);
      if (full.p.is_wall(i)) continue;
      const std::array<double, 3> af{full.p.ax[i], full.p.ay[i], full.p.az[i]},
          as{split.p.ax[i], split.p.ay[i], split.p.az[i]}, aw{weak.p.ax[i], weak.p.ay[i], weak.p.az[i]};
      const bool near_wall = full.p.y[i] < (wall_layers + 2.6) * dp;
      for (int a = 0; a < 3; ++a) {
        amax = std::max(amax, std::abs(af[a]));
        dmax = std::max(dmax, std::abs(af[a] - as[a]));
        excess = std::max(excess, std::abs(af[a] - aw[a]));
        if (near_wall && full.p.species[i] == static_cast<std::uint8_t>(Species::cytoplasm))
          excess_wall = std::max(excess_wall, std::abs(af[a] - aw[a]));
      }
    }
    std::printf("wall layers %d: largest |a| %.3e, split - whole %.3e, the excess term's largest %.3e (cytoplasm "
                "within 2h of the walls: %.3e)\n", wall_layers, amax, dmax, excess, excess_wall);
    EXPECT_LT(dmax, 1e-5 * amax);
    EXPECT_GT(excess, 0.1 * amax) << "the test would not see a wrong excess term";
    if (wall_layers > 0) {
      EXPECT_GT(excess_wall, 0.02 * amax) << "no cytoplasm pair with the walls";
    }
  }
}

// A periodic lattice of cytoplasm with random velocities (small: the force limit stays far) at
// the sub-stepped run's step (the plasma-viscosity limit, 5x the cytoplasm's explicit one):
// decays over 150 steps with the sub-steps; without them the same step grows within 10 steps.
TEST(ViscousSubsteps, StableWhereTheExplicitStepIsNot) {
  const double dp = 0.5, h = 1.3 * dp;
  const auto growth = [&](bool substeps, double visc, int steps) {
    std::mt19937 gen(9);
    auto B = lattice(dp, 10, 10, 10, 0.0, 1e9, [&](double, double, double) { return random_velocity(gen, 1e-6); });
    auto prm = params(dp, 0.05);  // the sound's step (cfl h / c = 3.25 us) far longer: the viscous limit sets dt
    prm.delta = 0;
    prm.visc = visc;
    if (substeps) prm.mu_explicit = kMuPl;
    flow::SphSolver s(B.p, B.box, prm);
    s.initialize(false);
    const double e0 = kinetic(B.p);
    for (int n = 0; n < steps; ++n) {
      if (n == 0) {  // (the unstable run's growing accelerations shorten its later steps)
        const double mu_step = substeps ? kMuPl : kMuCyt;
        EXPECT_NEAR(s.next_dt(), visc * h * h * kRhoCyt / mu_step, 1e-12) << "the viscous limit sets the step";
      }
      s.step();
    }
    if (substeps) std::printf("sub-steps per step: %.2f\n", double(s.substeps) / double(s.substep_steps));
    return kinetic(B.p) / e0;
  };
  const double g_split = growth(true, 0.17, 150), g_explicit = growth(false, 0.17 * kMuCyt / kMuPl, 10),
               g_explicit_ok = growth(false, 0.17, 150);
  std::printf("kinetic energy / initial: %.3e sub-stepped after 150 steps of %.4f us, %.3e explicit after 10 steps "
              "of the same dt, %.3e explicit after 150 steps at its own limit\n", g_split, 0.17 * h * h * kRhoCyt / kMuPl,
              g_explicit, g_explicit_ok);
  EXPECT_LT(g_split, 1e-3);
  EXPECT_GT(g_explicit, 1e3);
  EXPECT_LT(g_explicit_ok, 1e-3);
}

// A shear wave u_x = A sin(k y) in cytoplasm decays as exp(-nu k^2 t) (analytic) and, on the
// lattice, as exp(-lambda t) with the discrete operator's eigenvalue
// lambda = 2 nu dp^3 sum_j |W'(r_j)| / r_j (1 - cos k y_j) (0.968 nu k^2 here): the sub-stepped run
// at its 5x longer step against both, as the explicit run.
TEST(ViscousSubsteps, ShearWaveDecaysAtTheAnalyticRate) {
  const double dp = 0.5, h = 1.3 * dp, Ly = 20 * dp, k = 2 * std::numbers::pi / Ly, A = 1e-3;
  const double nu = kMuCyt / kRhoCyt, t_end = 1.0 / (nu * k * k);  // one e-fold
  const Kernel kern(KernelType::wendland_c2, h);
  double sum = 0;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j)
      for (int l = -5; l <= 5; ++l) {
        const double r = dp * std::sqrt(double(i * i + j * j + l * l));
        if (r > 0 && r < 2 * h) sum += std::abs(kern.grad_factor(r)) * (1.0 - std::cos(k * j * dp));
      }
  const double lambda = 2 * nu * dp * dp * dp * sum;
  const auto amplitude = [&](bool substeps, double* dt_out) {
    auto B = lattice(dp, 9, 20, 9, 0.0, 1e9,
                     [&](double, double y, double) { return std::array<double, 3>{A * std::sin(k * y), 0, 0}; });
    auto prm = params(dp, 0.05);
    prm.delta = 0;
    if (substeps) prm.mu_explicit = kMuPl;
    flow::SphSolver s(B.p, B.box, prm);
    s.initialize(false);
    while (s.time + 1e-12 < t_end) s.step();
    *dt_out = s.next_dt();
    // projection on sin(k y) at the reached time, carried to t_end at the discrete rate
    double num = 0, den = 0;
    for (size_t i = 0; i < B.p.size(); ++i) {
      const double sn = std::sin(k * B.p.y[i]);
      num += B.p.vx[i] * sn;
      den += sn * sn;
    }
    return num / den / A * std::exp(lambda * (s.time - t_end));
  };
  double dt_split = 0, dt_explicit = 0;
  const double a_split = amplitude(true, &dt_split), a_explicit = amplitude(false, &dt_explicit);
  const double exact = std::exp(-1.0), discrete = std::exp(-lambda * t_end);
  std::printf("shear wave after one e-fold: %.5f sub-stepped (dt %.4f us), %.5f explicit (dt %.4f us); the lattice "
              "operator %.5f (lambda / nu k^2 = %.4f), analytic %.5f\n",
              a_split, dt_split, a_explicit, dt_explicit, discrete, lambda / (nu * k * k), exact);
  EXPECT_GT(dt_split, 4.0 * dt_explicit);
  EXPECT_NEAR(a_explicit / discrete, 1.0, 0.015);
  EXPECT_NEAR(a_split / discrete, 1.0, 0.015);
  EXPECT_NEAR(a_explicit / exact, 1.0, 0.03);
  EXPECT_NEAR(a_split / exact, 1.0, 0.03);
}

// Plasma with a cytoplasm drop, random velocities, periodic: total momentum after 200 steps
// with the sub-steps, to rounding.
TEST(ViscousSubsteps, MomentumConserved) {
  const double dp = 0.5;
  std::mt19937 gen(13);
  auto B = lattice(dp, 10, 10, 10, 0.1, 1.8, [&](double, double, double) { return random_velocity(gen); });
  auto prm = params(dp, 0.5);
  prm.delta = 0;
  prm.mu_explicit = kMuPl;
  const auto momentum = [&] {
    std::array<double, 3> P{0, 0, 0};
    for (size_t i = 0; i < B.p.size(); ++i) {
      P[0] += B.p.m[i] * B.p.vx[i];
      P[1] += B.p.m[i] * B.p.vy[i];
      P[2] += B.p.m[i] * B.p.vz[i];
    }
    return P;
  };
  double scale = 0;
  for (size_t i = 0; i < B.p.size(); ++i) scale += B.p.m[i] * std::abs(B.p.vx[i]);
  const auto P0 = momentum();
  flow::SphSolver s(B.p, B.box, prm);
  s.initialize(false);
  for (int n = 0; n < 200; ++n) s.step();
  ASSERT_GT(s.substeps, s.substep_steps) << "more than one sub-step per step in this test";
  const auto P1 = momentum();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(P1[a], P0[a], 1e-12 * scale) << "axis " << a;
}
