// SPH building blocks and analytic flows between plates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rbc/sph/kernel.hpp"
#include "rbc/sph/neighbours.hpp"
#include "rbc/sph/particles.hpp"
#include "seeding.hpp"
#include "sph_solver.hpp"

using namespace rbc;
using namespace rbc::sph;

class KernelTest : public ::testing::TestWithParam<KernelType> {};

TEST_P(KernelTest, NormalisedAndGradientConsistent) {
  const Kernel k(GetParam(), 0.65);
  // integral of W over the support = 1 (radial quadrature)
  const int n = 20000;
  const double R = k.support();
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * R / n;
    s += 4 * std::numbers::pi * r * r * k.W(r) * R / n;
  }
  EXPECT_NEAR(s, 1.0, 1e-6);
  // W'(r)/r against finite differences of W
  for (double r = 0.01; r < R; r += 0.037) {
    const double fd = (k.W(r + 1e-7) - k.W(r - 1e-7)) / 2e-7;
    EXPECT_NEAR(k.grad_factor(r) * r, fd, 1e-6 * std::abs(k.W(0)) / k.h()) << "r=" << r;
  }
  EXPECT_EQ(k.W(R), 0.0);
  EXPECT_EQ(k.grad_factor(R), 0.0);
  // lattice sum: sum_j V W_ij ~ 1 and sum_j V grad W_ij = 0 on a full lattice (h = 1.3 dp)
  const double dp = 0.5;
  const Kernel kl(GetParam(), 1.3 * dp);
  double sum = 0;
  double gx = 0;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int l = -6; l <= 6; ++l) {
        const double x = i * dp + 0.1 * dp, y = j * dp, z = l * dp;
        const double r = std::sqrt(x * x + y * y + z * z);
        sum += dp * dp * dp * kl.W(r);
        gx += dp * dp * dp * x * kl.grad_factor(r);
      }
  EXPECT_NEAR(sum, 1.0, 0.01);
  EXPECT_NEAR(gx, 0.0, 0.02 / dp);
}

INSTANTIATE_TEST_SUITE_P(Kernels, KernelTest, ::testing::Values(KernelType::wendland_c2, KernelType::cubic_spline));

TEST(Neighbours, VerletListMatchesBruteForcePeriodic) {
  std::mt19937 gen(5);
  Box box;
  box.lo = {0, -2, 0};
  box.hi = {6, 3, 5};
  box.periodic = {true, false, true};
  std::uniform_real_distribution<double> ux(0, 6), uy(-2, 3), uz(0, 5);
  const size_t n = 3000;
  std::vector<double> x(n), y(n), z(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = ux(gen);
    y[i] = uy(gen);
    z[i] = uz(gen);
  }
  const double r = 0.9, skin = 0.1;
  VerletList list(r, skin);
  std::vector<std::uint8_t> q(n, 1);
  list.build(box, {x, y, z}, q);
  size_t checked = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<std::uint32_t> brute;
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = box.wrap_delta(0, x[i] - x[j]), dy = box.wrap_delta(1, y[i] - y[j]),
                   dz = box.wrap_delta(2, z[i] - z[j]);
      if (dx * dx + dy * dy + dz * dz < (r + skin) * (r + skin)) brute.push_back(static_cast<std::uint32_t>(j));
    }
    auto got = std::vector<std::uint32_t>(list.of(i).begin(), list.of(i).end());
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, brute) << "particle " << i;
    checked += got.size();
  }
  EXPECT_GT(checked, n * 5);  // the test exercised real neighbourhoods
  // wrap-around pairs are present
  bool seam = false;
  for (size_t i = 0; i < n && !seam; ++i)
    for (auto j : list.of(i)) seam = seam || std::abs(x[i] - x[j]) > 3;
  EXPECT_TRUE(seam);
}

// The half lists the solver uses (walls exclusive: a wall lists no wall; a fluid-fluid pair
// once, under the smaller index; a fluid-wall pair under the fluid; fluid partners first, then
// walls, split(i) between them) against brute force with the minimum image, on a box only 3 neighbour cells long along a periodic axis (every cell is then
// a neighbour of every other, across the seam and not), with particles on the seam itself.
TEST(Neighbours, HalfListsWithExclusiveWallsMatchBruteForce) {
  std::mt19937 gen(11);
  Box box;
  box.lo = {-1, 0, 0};
  box.hi = {2.2, 4, 3.5};  // x: 3.2 long, 3 cells of 1.0667 for the list radius 1.0
  box.periodic = {true, false, true};
  std::uniform_real_distribution<double> ux(-1, 2.2), uy(0, 4), uz(0, 3.5), u(0, 1);
  const size_t n = 2000;
  std::vector<double> x(n), y(n), z(n);
  std::vector<std::uint8_t> wall(n), q(n, 1);
  for (size_t i = 0; i < n; ++i) {
    x[i] = ux(gen);
    y[i] = uy(gen);
    z[i] = uz(gen);
    wall[i] = u(gen) < 0.3;
    if (i % 97 == 0) x[i] = box.lo[0];  // on the seam
    if (i % 89 == 0) q[i] = 0;          // no list for these
  }
  const double r = 0.9, skin = 0.1, rl2 = (r + skin) * (r + skin);
  VerletList list(r, skin);
  list.build(box, {x, y, z}, q, wall, true);
  size_t fluid_wall = 0, seam = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<std::uint32_t> brute;
    for (size_t j = 0; j < n && q[i]; ++j) {
      if (j == i || (wall[i] && wall[j]) || (!wall[i] && !wall[j] && j < i)) continue;
      const double dx = box.wrap_delta(0, x[i] - x[j]), dy = box.wrap_delta(1, y[i] - y[j]),
                   dz = box.wrap_delta(2, z[i] - z[j]);
      if (dx * dx + dy * dy + dz * dz < rl2) brute.push_back(static_cast<std::uint32_t>(j));
    }
    auto got = std::vector<std::uint32_t>(list.of(i).begin(), list.of(i).end());
    // partitioned as built: the split(i) fluid partners first, then the walls
    ASSERT_LE(list.split(i), got.size());
    for (size_t k = 0; k < got.size(); ++k) ASSERT_EQ(wall[got[k]] != 0, k >= list.split(i)) << "particle " << i;
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, brute) << "particle " << i;
    for (auto j : got) {
      fluid_wall += !wall[i] && wall[j];
      seam += std::abs(x[i] - x[j]) > 1.6;
    }
  }
  EXPECT_GT(fluid_wall, n);  // the rules were exercised
  EXPECT_GT(seam, n / 10);
}

TEST(Neighbours, CellOrderIsAPermutationSortedByCell) {
  std::vector<double> x = {0.1, 2.5, 0.2, 1.4}, y = {0, 0, 0, 0}, z = {0, 0, 0, 0};
  Box box;
  box.lo = {0, -1, -1};
  box.hi = {3, 1, 1};
  box.periodic = {true, false, false};
  CellGrid g(box, 1.0, {x, y, z});
  EXPECT_EQ(g.order(), (std::vector<std::uint32_t>{0, 2, 3, 1}));
}

// A particle far outside the domain along a walled axis (fuzz_checkpoint: 6e257 um after one
// step from a corrupted checkpoint overflowed the int cell count, UB) is refused with an error,
// as is a grid far larger than the particles need; an ordinary spread is not.
TEST(Neighbours, FarParticleIsRefusedNotOverflowed) {
  Box box;
  box.lo = {0, -1, -1};
  box.hi = {3, 1, 1};
  box.periodic = {true, false, false};
  for (double far : {5.95573e257, 1e12, -3e9}) {
    std::vector<double> x = {0.1, 2.5, 0.2, 1.4}, y = {0, 0, far, 0}, z = {0, 0, 0, 0};
    try {
      CellGrid g(box, 1.0, {x, y, z});
      ADD_FAILURE() << "a particle at y = " << far << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("far outside the domain"), std::string::npos) << e.what();
    }
  }
  // 1000 um along a walled axis with four particles: 1000 cells, well inside the budget
  std::vector<double> x = {0.1, 2.5, 0.2, 1.4}, y = {0, 0, 1000, 0}, z = {0, 0, 0, 0};
  CellGrid g(box, 1.0, {x, y, z});
  EXPECT_EQ(g.dims()[1], 1001);
  // a periodic axis far longer than a grid may be (fuzz_checkpoint: a box of 1e259 um overflowed
  // the int cell count, UB) is refused too
  for (double len : {1.1e259, 1e12}) {
    Box huge = box;
    huge.hi[0] = len;
    EXPECT_THROW(CellGrid(huge, 1.0, {x, y, z}), std::runtime_error) << "periodic length " << len;
  }
}

namespace {

struct ChannelRun {
  std::vector<double> y, u, u_exact;
  double rel_l2 = 0;
};

// Body-force (g) and/or plate-driven (v) flow between plates at y = +-H/2.
flow::Seeded channel(double H, double dp, double v) {
  return flow::seed_channel({2.5, H, 2.5, v}, dp, 3, 1.025, 1.025);
}

flow::SphParams params(double dp, double g, double c) {
  flow::SphParams p;
  p.dp = dp;
  p.h = 1.3 * dp;
  p.c = c;
  p.delta = 0.1;
  for (auto& s : p.species) {
    s.rho0 = 1.025;
    s.mu = 1.0;
    s.g = {g, 0, 0};
  }
  return p;
}

// Averages u_x in bins of y (one bin per lattice layer) and compares with `exact`.
template <class Exact>
ChannelRun profile(const ParticleSet& p, double H, double dp, Exact exact) {
  const int ny = static_cast<int>(std::lround(H / dp));
  std::vector<double> s(ny, 0), c(ny, 0);
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.is_wall(i)) continue;
    const int b = std::clamp(static_cast<int>(std::floor((p.y[i] + 0.5 * H) / dp)), 0, ny - 1);
    s[b] += p.vx[i];
    c[b] += 1;
  }
  ChannelRun r;
  double num = 0, den = 0;
  for (int b = 0; b < ny; ++b) {
    const double y = -0.5 * H + (b + 0.5) * dp;
    r.y.push_back(y);
    r.u.push_back(s[b] / c[b]);
    r.u_exact.push_back(exact(y));
    num += (r.u.back() - r.u_exact.back()) * (r.u.back() - r.u_exact.back());
    den += r.u_exact.back() * r.u_exact.back();
  }
  r.rel_l2 = std::sqrt(num / den);
  return r;
}

void run_until(flow::SphSolver& s, double t_end) {
  while (s.time + 1e-12 < t_end) s.step();
}

}  // namespace

// Every flow validation runs with the pair loop in double and in mixed precision (sph.precision).
class Precision : public ::testing::TestWithParam<bool> {
 protected:
  flow::SphParams with_precision(flow::SphParams p) const {
    p.mixed_precision = GetParam();
    return p;
  }
};
INSTANTIATE_TEST_SUITE_P(Arith, Precision, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "mixed" : "double"; });

TEST_P(Precision, PlanePoiseuilleTransientAndSteadyMatchAnalytic) {
  const double H = 5.0, dp = 0.25, nu = 1.0 / 1.025;
  const double umax = 0.01, g = 8 * nu * umax / (H * H);
  auto seed = channel(H, dp, 0.0);
  flow::SphSolver s(seed.particles, seed.box, with_precision(params(seed.dp, g, 0.2)));
  s.initialize(false);
  auto series = [&](double y, double t) {
    const double yp = y + 0.5 * H;
    double u = g / (2 * nu) * yp * (H - yp);
    for (int n = 0; n < 200; ++n) {
      const double k = 2 * n + 1;
      u -= 4 * g * H * H / (nu * std::pow(std::numbers::pi * k, 3)) * std::sin(std::numbers::pi * k * yp / H) *
           std::exp(-k * k * std::numbers::pi * std::numbers::pi * nu * t / (H * H));
    }
    return u;
  };
  const double t1 = 0.05 * H * H / nu;
  run_until(s, t1);
  const auto tr = profile(seed.particles, H, seed.dp, [&](double y) { return series(y, s.time); });
  std::printf("plane Poiseuille transient t = %.3f us (0.05 H^2/nu): rel L2 %.4f\n", s.time, tr.rel_l2);
  EXPECT_LE(tr.rel_l2, 0.05);
  run_until(s, 1.0 * H * H / nu);
  const auto st = profile(seed.particles, H, seed.dp, [&](double y) { return series(y, 1e9); });
  std::printf("plane Poiseuille steady (t = H^2/nu): rel L2 %.4f, centre u %.5f (exact %.5f), steps %ld\n",
              st.rel_l2, st.u[st.u.size() / 2], st.u_exact[st.u.size() / 2], s.steps);
  for (size_t b = 0; b < st.y.size(); ++b) std::printf("  y %+.3f u %.6f exact %.6f ratio %.4f\n", st.y[b], st.u[b], st.u_exact[b], st.u[b] / st.u_exact[b]);
  EXPECT_LE(st.rel_l2, 0.03);
  EXPECT_LT(s.stats().max_density_error, 0.01);
}

TEST_P(Precision, CouetteLinearProfile) {
  const double H = 5.0, dp = 0.25, nu = 1.0 / 1.025, v = 0.01;
  auto seed = channel(H, dp, v);
  flow::SphSolver s(seed.particles, seed.box, with_precision(params(seed.dp, 0.0, 0.2)));
  s.initialize(false);
  run_until(s, 1.0 * H * H / nu);
  const auto st = profile(seed.particles, H, seed.dp, [&](double y) { return v * y / (0.5 * H); });
  double maxdev = 0;
  for (size_t b = 0; b < st.y.size(); ++b) maxdev = std::max(maxdev, std::abs(st.u[b] - st.u_exact[b]));
  std::printf("Couette: rel L2 %.4f, max deviation %.3e of plate speed %.3e\n", st.rel_l2, maxdev, v);
  EXPECT_LE(st.rel_l2, 0.02);
  EXPECT_LE(maxdev, 0.02 * v);
}

TEST_P(Precision, PeriodicBoxMomentumConservedWithoutWalls) {
  // fluid only, periodic in all directions, random initial velocities
  ParticleSet p;
  const double dp = 0.5;
  std::mt19937 gen(11);
  std::normal_distribution<double> nd(0, 0.01);
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i) {
        p.add((i + 0.5) * dp, (j + 0.5) * dp, (k + 0.5) * dp, Species::plasma, 1.025 * dp * dp * dp, 1.025);
        p.vx.back() = nd(gen);
        p.vy.back() = nd(gen);
        p.vz.back() = nd(gen);
      }
  Box box;
  box.lo = {0, 0, 0};
  box.hi = {5, 5, 5};
  box.periodic = {true, true, true};
  auto prm = params(dp, 0.0, 0.5);
  prm.delta = 0.0;
  flow::SphSolver s(p, box, with_precision(prm));
  auto momentum = [&] {
    std::array<double, 3> P{0, 0, 0};
    for (size_t i = 0; i < p.size(); ++i) {
      P[0] += p.m[i] * p.vx[i];
      P[1] += p.m[i] * p.vy[i];
      P[2] += p.m[i] * p.vz[i];
    }
    return P;
  };
  const auto P0 = momentum();
  double scale = 0;
  for (size_t i = 0; i < p.size(); ++i) scale += p.m[i] * std::abs(p.vx[i]);
  s.initialize(false);
  for (int n = 0; n < 200; ++n) s.step();
  const auto P1 = momentum();
  // each pair's force and reaction come from the same terms: exact to the rounding of the
  // arithmetic (double 1e-16, float 1e-7 per step)
  const double tol = GetParam() ? 1e-5 : 1e-12;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(P1[a], P0[a], tol * scale) << "axis " << a;
}

// Issue #9: the density diffusion acts only within one group (plasma; one cell's cytoplasm;
// one membrane), and the membrane contact force acts between a membrane node and any other
// group, a_i = eps c^2 / dp m_j / (rho_plasma dp^3) (1 - r / r_c)^2 r_ij / r, equal and
// opposite. A cluster of particles of four groups at rest with random densities: the solver's
// accelerations and density rates against a brute-force evaluation of the pressure, contact
// and diffusion terms (the viscous and continuity terms vanish at rest), and total momentum.
TEST_P(Precision, DiffusionWithinGroupsAndMembraneContact) {
  ParticleSet p;
  const double dp = 0.5;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> pos(9.0, 11.0), dev(-0.01, 0.01);
  struct Kind { Species s; int cell; };
  const Kind kinds[] = {{Species::plasma, -1}, {Species::cytoplasm, 0}, {Species::membrane, 0}, {Species::membrane, 1}};
  auto prm = params(dp, 0.0, 10.0);
  prm.species[int(Species::cytoplasm)].rho0 = 1.05;
  prm.species[int(Species::membrane)].rho0 = 1.098;
  prm.contact = 0.2;
  prm.contact_range = 0.75;
  for (int k = 0; k < 48; ++k) {
    const Kind kd = kinds[k % 4];
    const double rho0 = prm.species[int(kd.s)].rho0;
    p.add(pos(gen), pos(gen), pos(gen), kd.s, rho0 * dp * dp * dp, rho0 * (1 + dev(gen)));
    p.cell.back() = kd.cell;
  }
  Box box;
  box.lo = {0, 0, 0};
  box.hi = {20, 20, 20};
  box.periodic = {true, true, true};
  flow::SphSolver s(p, box, with_precision(prm));
  s.initialize(false);  // sorts the particles and computes the rates
  const Kernel W(prm.kernel, prm.h);
  const double K = prm.contact * prm.c * prm.c / (dp * prm.species[0].rho0 * dp * dp * dp);
  const double rc = prm.contact_range * dp, diff = 2 * prm.delta * prm.h * prm.c;
  double scale = 0, rscale = 0, across = 0;
  std::array<double, 3> P{0, 0, 0};
  for (size_t i = 0; i < p.size(); ++i) {
    const int gi = flow::SphSolver::diffusion_group(p.species[i], p.cell[i]);
    double a[3] = {0, 0, 0}, dr = 0;
    const double pi = prm.c * prm.c * (p.rho[i] - prm.species[p.species[i]].rho0);
    for (size_t j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      const double d[3] = {p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]};
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const int gj = flow::SphSolver::diffusion_group(p.species[j], p.cell[j]);
      const double pj = prm.c * prm.c * (p.rho[j] - prm.species[p.species[j]].rho0);
      const double F = W.grad_factor(r);
      const bool touch = gi != gj && (gi < 0 || gj < 0);
      const double fc = touch && r < rc ? K * (1 - r / rc) * (1 - r / rc) / r : 0.0;
      for (int ax = 0; ax < 3; ++ax) a[ax] += p.m[j] * (fc - (pi / (p.rho[i] * p.rho[i]) + pj / (p.rho[j] * p.rho[j])) * F) * d[ax];
      const double ddev = (p.rho[j] - prm.species[p.species[j]].rho0) - (p.rho[i] - prm.species[p.species[i]].rho0);
      if (gi == gj) dr -= p.m[j] / p.rho[j] * diff * ddev * F;
      else if (F != 0 && ddev != 0) across += 1;  // a pair the old rule would have diffused across
      scale = std::max(scale, std::abs(p.m[j] * fc * r));
    }
    const double got[3] = {p.ax[i], p.ay[i], p.az[i]};
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_NEAR(got[ax], a[ax], (GetParam() ? 2e-4 : 1e-10) * (std::abs(a[ax]) + 1.0)) << "particle " << i << " axis " << ax;
      P[ax] += p.m[i] * got[ax];
    }
    EXPECT_NEAR(p.drho[i], dr, (GetParam() ? 2e-4 : 1e-10) * (std::abs(dr) + 1e-3)) << "particle " << i;
    rscale = std::max(rscale, std::abs(dr));
  }
  EXPECT_GT(scale, 0.0);   // some contact pairs were in range
  EXPECT_GT(across, 0.0);  // and some pairs of different groups
  EXPECT_GT(rscale, 0.0);
  for (int ax = 0; ax < 3; ++ax) EXPECT_NEAR(P[ax], 0.0, (GetParam() ? 1e-4 : 1e-10) * scale * p.size());
}

// delta-SPH (SphParams::diffusion_correction): on a linear density field the renormalised
// gradient is the field's own, at every particle, also where the partners of one group are cut
// off (a block of plasma beside a block of one cell's cytoplasm, jittered, free edges), and the
// corrected diffusion is zero there, where the uncorrected one (Molteni) is not.
TEST_P(Precision, DeltaSphIsExactForALinearDensityField) {
  const double dp = 0.5;
  const std::array<double, 3> g{2e-3, -1e-3, 1.5e-3};  // pg/um^4
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> jitter(-0.15 * dp, 0.15 * dp);
  const auto make = [&](bool correct, ParticleSet& p) {
    auto prm = params(dp, 0.0, 10.0);
    prm.species[int(Species::cytoplasm)].rho0 = 1.05;
    prm.diffusion_correction = correct;
    gen.seed(11);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 8; ++j)
        for (int k = 0; k < 8; ++k) {
          const double x = 5 + i * dp + jitter(gen), y = 5 + j * dp + jitter(gen), z = 5 + k * dp + jitter(gen);
          const Species sp = i < 6 ? Species::plasma : Species::cytoplasm;
          const double rho0 = prm.species[int(sp)].rho0;
          p.add(x, y, z, sp, rho0 * dp * dp * dp, rho0 + g[0] * x + g[1] * y + g[2] * z);
          p.cell.back() = sp == Species::plasma ? -1 : 0;
        }
    return prm;
  };
  Box box;
  box.lo = {0, 0, 0};
  box.hi = {20, 20, 20};
  box.periodic = {false, false, false};
  ParticleSet pc, pm;
  const auto prm_c = make(true, pc), prm_m = make(false, pm);
  flow::SphSolver sc(pc, box, with_precision(prm_c)), sm(pm, box, with_precision(prm_m));
  sc.initialize(false);
  sm.initialize(false);
  const double tol = GetParam() ? 2e-3 : 1e-9;
  double molteni = 0, corrected = 0;
  for (size_t i = 0; i < pc.size(); ++i) {
    const auto G = sc.density_gradient(i);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(G[a], g[a], tol * 2e-3) << "particle " << i << " axis " << a;
    corrected = std::max(corrected, std::abs(pc.drho[i]));
    molteni = std::max(molteni, std::abs(pm.drho[i]));
    const auto Gm = sm.density_gradient(i);
    EXPECT_EQ(Gm[0], 0.0);  // not computed without the correction
  }
  // the velocities are 0: the density rate is the diffusion alone
  EXPECT_GT(molteni, 1e-3);
  EXPECT_LT(corrected, (GetParam() ? 2e-3 : 1e-9) * molteni) << "uncorrected " << molteni;
}

// Issue #12: the viscous time step. On a periodic cubic lattice of one fluid the Gershgorin
// bound of SphSolver::viscous_bound is 1 / (2 h^2 dp^3 sum_j |W'(r_j)| / r_j) (lattice sum over
// the offsets inside the support); the operator's true limit is set by its largest Fourier
// eigenvalue, lambda(k) = 2 nu dp^3 sum_j |W'(r_j)| / r_j (1 - cos k . r_j), dt lambda <= 2.
// Both are computed here independently of the solver, and the solver is run with random
// velocities of tiny amplitude (a linear problem: the lattice does not move) at viscous numbers
// below and above the true limit: the kinetic energy decays below it and grows above it.
namespace {

struct LatticeFigures {
  double gershgorin = 0, limit = 0;
};

LatticeFigures lattice_figures(double dp, double h) {
  const Kernel kern(KernelType::wendland_c2, h);
  std::vector<std::array<double, 4>> offs;  // x, y, z, |W'| / r
  double sum = 0;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j)
      for (int k = -5; k <= 5; ++k) {
        const double r = dp * std::sqrt(double(i * i + j * j + k * k));
        if (r == 0 || r >= 2 * h) continue;
        const double f = std::abs(kern.grad_factor(r));
        offs.push_back({i * dp, j * dp, k * dp, f});
        sum += f;
      }
  LatticeFigures out;
  out.gershgorin = 1.0 / (2.0 * h * h * dp * dp * dp * sum);
  double lam = 0;  // lambda / (2 nu dp^3), largest over a grid of wave vectors
  const int nk = 24;
  for (int a = 0; a <= nk; ++a)
    for (int b = 0; b <= nk; ++b)
      for (int c = 0; c <= nk; ++c) {
        const double kx = std::numbers::pi / dp * a / nk, ky = std::numbers::pi / dp * b / nk,
                     kz = std::numbers::pi / dp * c / nk;
        double l = 0;
        for (const auto& o : offs) l += o[3] * (1.0 - std::cos(kx * o[0] + ky * o[1] + kz * o[2]));
        lam = std::max(lam, l);
      }
  out.limit = 1.0 / (h * h * dp * dp * dp * lam);  // dt = visc h^2 / nu with 2 nu dp^3 lam dt = 2
  return out;
}

struct Lattice {
  ParticleSet p;
  Box box;
};

Lattice lattice_with_noise(double dp, int n, double amplitude) {
  Lattice L;
  std::mt19937 gen(3);
  std::normal_distribution<double> nd(0, amplitude);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        L.p.add((i + 0.5) * dp, (j + 0.5) * dp, (k + 0.5) * dp, Species::plasma, 1.025 * dp * dp * dp, 1.025);
        L.p.vx.back() = nd(gen);
        L.p.vy.back() = nd(gen);
        L.p.vz.back() = nd(gen);
      }
  // no mean flow (the one mode that neither decays nor grows)
  double mx = 0, my = 0, mz = 0;
  for (size_t i = 0; i < L.p.size(); ++i) mx += L.p.vx[i], my += L.p.vy[i], mz += L.p.vz[i];
  for (size_t i = 0; i < L.p.size(); ++i) {
    L.p.vx[i] -= mx / L.p.size();
    L.p.vy[i] -= my / L.p.size();
    L.p.vz[i] -= mz / L.p.size();
  }
  L.box.lo = {0, 0, 0};
  L.box.hi = {n * dp, n * dp, n * dp};
  L.box.periodic = {true, true, true};
  return L;
}

double kinetic(const ParticleSet& p) {
  double e = 0;
  for (size_t i = 0; i < p.size(); ++i) e += p.m[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  return 0.5 * e;
}

}  // namespace

TEST(ViscousStep, GershgorinBoundOnALattice) {
  const double dp = 0.5, h = 1.3 * dp;
  const auto ref = lattice_figures(dp, h);
  std::printf("cubic lattice, h = 1.3 dp, Wendland C2: Gershgorin bound %.4f, true limit %.4f (Morris 0.125)\n",
              ref.gershgorin, ref.limit);
  auto L = lattice_with_noise(dp, 10, 0.0);
  flow::SphSolver s(L.p, L.box, params(dp, 0.0, 0.5));
  s.initialize(false);
  EXPECT_NEAR(s.viscous_bound(), ref.gershgorin, 1e-9 * ref.gershgorin);
  EXPECT_GT(ref.gershgorin, 0.125);
  EXPECT_GT(ref.limit, ref.gershgorin);
}

TEST(ViscousStep, StableBelowTheLimitUnstableAbove) {
  const double dp = 0.5, h = 1.3 * dp;
  const auto ref = lattice_figures(dp, h);
  // ratio of the kinetic energy after 150 steps to the initial one at viscous number visc
  const auto growth = [&](double visc) {
    auto L = lattice_with_noise(dp, 10, 1e-6);
    auto prm = params(dp, 0.0, 0.05);  // the sound's step (cfl h / c = 3.25 us) far longer
    prm.visc = visc;
    flow::SphSolver s(L.p, L.box, prm);
    s.initialize(false);
    const double e0 = kinetic(L.p);
    for (int n = 0; n < 150; ++n) s.step();
    EXPECT_NEAR(s.next_dt(), visc * h * h / (1.0 / 1.025), 1e-12) << "the viscous limit sets the step";
    return kinetic(L.p) / e0;
  };
  const double g_bound = growth(ref.gershgorin), g_below = growth(0.95 * ref.limit), g_above = growth(1.05 * ref.limit);
  std::printf("kinetic energy after 150 steps / initial: %.3e at the Gershgorin bound %.4f, %.3e at 0.95 x the "
              "limit, %.3e at 1.05 x the limit\n", g_bound, ref.gershgorin, g_below, g_above);
  EXPECT_LT(g_bound, 1e-3);
  EXPECT_LT(g_below, 1.0);
  EXPECT_GT(g_above, 1e3);
}
