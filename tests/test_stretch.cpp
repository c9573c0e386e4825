// S7 stretching (issue #14): the bead load, the network's shear modulus on this mesh, and the
// force-extension curve's limits (zero force, monotonic, small-force linear elasticity).
#include <gtest/gtest.h>

#include <cmath>

#include "rbc/measures.hpp"
#include "rbc/mesh.hpp"
#include "rest_shape.hpp"
#include "stretching.hpp"

using namespace rbc;

namespace {

constexpr double pN = 1e-3;  // internal force unit: nN

struct Cell {
  std::shared_ptr<const Topology> topo;
  std::unique_ptr<Membrane> m;
  Points rest;
};

// A rest shape minimised with the given moduli (shapegen's job, default moduli scaled).
Cell make_cell(int nodes, double ks_factor, double kb_factor) {
  const SurfaceMesh s = make_sphere_mesh(nodes, 3.1);
  Cell c;
  c.topo = std::make_shared<const Topology>(s.topo);
  MembraneModuli mod = MembraneModuli::defaults();
  mod.K_S *= ks_factor;
  mod.K_B *= kb_factor;
  c.m = std::make_unique<Membrane>(c.topo, MembraneReference::from_sphere(*c.topo, s.x, 0.6), mod);
  shapegen::MinimizerOptions opt;
  opt.progress_every = 0;
  c.rest = shapegen::minimize_rest_shape(*c.m, shapegen::initial_shape(s.x, "oblate", 0.6), opt, nullptr).x;
  return c;
}

shapegen::MinimizerOptions quiet() {
  shapegen::MinimizerOptions o;
  o.progress_every = 0;
  return o;
}

}  // namespace

// The bead potential's force is minus its gradient (central differences), and its net force
// is zero.
TEST(Stretch, BeadLoadForceIsMinusGradient) {
  const Cell c = make_cell(162, 1, 1);
  const auto frame = stretch::disc_frame(*c.topo, c.rest);
  const auto patches = stretch::contact_patches(c.rest, frame, 2.0);
  const stretch::BeadLoad load(patches, frame.pull, 50 * pN);
  Points x = c.rest, f = Points::Zero(3, x.cols());
  x.colwise() += Eigen::Vector3d(0.3, -0.2, 0.1);
  load.add(x, f);
  EXPECT_LT(f.rowwise().sum().norm(), 1e-15);
  const double h = 1e-6;
  double worst = 0;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    for (int d = 0; d < 3; ++d) {
      Points xp = x, xm = x, g = Points::Zero(3, x.cols());
      xp(d, i) += h;
      xm(d, i) -= h;
      const double fd = -(load.add(xp, g) - load.add(xm, g)) / (2 * h);
      worst = std::max(worst, std::abs(fd - f(d, i)));
    }
  EXPECT_LT(worst, 1e-9 * 50 * pN);
  EXPECT_GT(patches.plus.size(), 2u);
  EXPECT_GT(patches.minus.size(), 2u);
}

// The shear modulus this mesh gives: the spring energy of a homogeneous pure shear
// (x, y, z) -> ((1 + e) x, (1 - e) y, z) of the unstressed reference sphere, against the
// continuum energy of a membrane with mu = lambda = sqrt(3) K_S / 4 (the equilateral
// network's moduli): integral of mu (e:e + (tr e)^2 / 2) over the sphere = (16/15) 4 pi R^2 mu e^2
// (surface strain P G P, G = diag(e, -e, 0), P the tangent projector).
TEST(Stretch, MeshShearModulusIsTheLatticeValue) {
  for (int nodes : {600, 954}) {
    const SurfaceMesh s = make_sphere_mesh(nodes, 3.1);
    auto topo = std::make_shared<const Topology>(s.topo);
    const Membrane m(topo, MembraneReference::from_sphere(*topo, s.x, 0.6), MembraneModuli::defaults());
    const double e = 1e-4;
    Points x = s.x;
    x.row(0) *= 1 + e;
    x.row(1) *= 1 - e;
    const double E = m.energies(x).get("stretching");
    const double area = surface_area(*topo, s.x);
    const double mu_mesh = E / ((16.0 / 15.0) * area * e * e);
    const double mu_lattice = m.moduli().shear_modulus();  // sqrt(3) K_S / 4 for harmonic springs;
    std::printf("%d nodes: mu from the mesh %.5g, lattice sqrt(3) K_S / 4 = %.5g nN/um (ratio %.4f)\n", nodes,
                mu_mesh, mu_lattice, mu_mesh / mu_lattice);
    EXPECT_NEAR(mu_mesh / mu_lattice, 1.0, 0.05);
  }
}

// The same fit for the WLC-POW springs (issue #31, item 1): p from mu0 = 6.3 uN/m and the
// mesh's mean rest length, each spring stress-free at its own l0 (so lambda = mu, the fit's
// continuum energy holds as it is). rbc/wlc_pow.hpp states the relation; the spring
// stiffness f'(l0) is proportional to 1/l0, so the mesh's spread of rest lengths puts the
// fitted mu slightly off mu0. Both signs of the strain, to see the fit is linear.
TEST(Stretch, MeshShearModulusIsMu0ForWlcPowSprings) {
  for (int nodes : {600, 954}) {
    const SurfaceMesh s = make_sphere_mesh(nodes, 3.1);
    auto topo = std::make_shared<const Topology>(s.topo);
    MembraneModuli mod = MembraneModuli::defaults();
    mod.stretching = StretchingForm::wlc_pow;
    mod.mu0 = 6.3e-3;  // nN/um
    const Membrane m(topo, MembraneReference::from_sphere(*topo, s.x, 0.6), mod);
    const double area = surface_area(*topo, s.x);
    for (double e : {1e-4, -1e-4}) {
      Points x = s.x;
      x.row(0) *= 1 + e;
      x.row(1) *= 1 - e;
      const double E = m.energies(x).get("stretching");
      const double mu_mesh = E / ((16.0 / 15.0) * area * e * e);
      std::printf("%d nodes, wlc-pow, strain %+.0e: mu from the mesh %.5g, mu0 %.5g nN/um (ratio %.4f)\n", nodes, e,
                  mu_mesh, mod.mu0, mu_mesh / mod.mu0);
      EXPECT_NEAR(mu_mesh / mod.mu0, 1.0, 0.05);
    }
    EXPECT_DOUBLE_EQ(m.moduli().shear_modulus(), mod.mu0);
  }
}

// At zero force the minimiser keeps the rest shape: the same diameters as the rest shape's.
TEST(Stretch, ZeroForceGivesTheRestShape) {
  const Cell c = make_cell(600, 1, 1);
  const auto frame = stretch::disc_frame(*c.topo, c.rest);
  const auto patches = stretch::contact_patches(c.rest, frame, 2.0);
  const auto r = stretch::stretch_series(*c.m, c.rest, frame, patches, {0.0}, quiet(), 1e-3 * pN, 0.0, nullptr);
  const DiscShape d = analyse_disc(*c.topo, c.rest);
  EXPECT_NEAR(r.rows[0].axial, extent(c.rest, frame.pull), 1e-6);
  EXPECT_NEAR(r.rows[0].transverse, largest_transverse_extent(c.rest, frame.pull), 1e-6);
  EXPECT_NEAR(r.rows[0].axial, d.diameter, 0.05);  // the extreme nodes against the mean outer radius
  EXPECT_LT((r.shapes[0] - c.rest).colwise().norm().maxCoeff(), 1e-6);
}

// On the default membrane the axial diameter grows and the transverse one shrinks with every
// force step, the area stays within 0.5 % and every step converges.
TEST(Stretch, DiametersAreMonotonicInForce) {
  const Cell c = make_cell(600, 1, 1);
  const auto frame = stretch::disc_frame(*c.topo, c.rest);
  const auto patches = stretch::contact_patches(c.rest, frame, 2.0);
  const auto forces = stretch::force_list(40 * pN, 8);
  const auto r = stretch::stretch_series(*c.m, c.rest, frame, patches, forces, quiet(), 1e-3 * pN, 0.0, nullptr);
  for (size_t k = 0; k < r.rows.size(); ++k) {
    std::printf("F %5.1f pN  axial %.4f  transverse %.4f  A/A0 %.5f  V/V0 %.4f  residual %.2g pN\n",
                r.rows[k].force / pN, r.rows[k].axial, r.rows[k].transverse, r.rows[k].area_ratio,
                r.rows[k].volume_ratio, r.rows[k].max_residual / pN);
    EXPECT_LE(r.rows[k].max_residual, 1e-3 * pN);
    EXPECT_NEAR(r.rows[k].area_ratio, 1.0, 0.005);
    if (k == 0) continue;
    EXPECT_GT(r.rows[k].axial, r.rows[k - 1].axial) << "F = " << r.rows[k].force / pN << " pN";
    EXPECT_LT(r.rows[k].transverse, r.rows[k - 1].transverse) << "F = " << r.rows[k].force / pN << " pN";
  }
}

// Linear response of the discrete model at the rest shape: u = H^+ b, H the Hessian of the
// membrane energy (central differences of the forces), b the bead load per unit force with the
// six rigid-body modes projected out. Returns d(bead distance)/dF: the patches' mean u.pull,
// plus minus minus (linear in the positions, unlike the extent, whose extreme node can change).
double hessian_axial_compliance(const Membrane& m, const Points& x, const stretch::Patches& p,
                                const stretch::Frame& fr) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd H(n, n);
  Points f1(3, x.cols()), f2(3, x.cols());
  const double h = 1e-4;
  for (Eigen::Index k = 0; k < n; ++k) {
    Points xp = x, xm = x;
    xp.data()[k] += h;
    xm.data()[k] -= h;
    m.forces(xp, f1);
    m.forces(xm, f2);
    H.col(k) = -Eigen::Map<const Eigen::VectorXd>(f1.data(), n) + Eigen::Map<const Eigen::VectorXd>(f2.data(), n);
    H.col(k) /= 2 * h;
  }
  EXPECT_LT((H - H.transpose()).norm(), 1e-6 * H.norm());
  H = 0.5 * (H + H.transpose()).eval();
  const stretch::BeadLoad unit(p, fr.pull, 1.0);
  const Points bf = unit.force_field(static_cast<int>(x.cols()));
  Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(bf.data(), n);
  // rigid modes: three translations and three rotations about the centroid, orthonormalised
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, 6);
  const Eigen::Vector3d c = centroid(x);
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    for (int d = 0; d < 3; ++d) {
      R(3 * i + d, d) = 1;
      R.block<3, 1>(3 * i, 3 + d) = Eigen::Vector3d::Unit(d).cross(x.col(i) - c);
    }
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(R).householderQ() * Eigen::MatrixXd::Identity(n, 6);
  b -= Q * (Q.transpose() * b);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n) - Q * Q.transpose();
  // (P H P + Q Q^T) is regular: its solution is the pseudo-inverse solution on the complement
  const Eigen::VectorXd u = (P * H * P + Q * Q.transpose()).ldlt().solve(b);
  double d = 0;
  for (int i : p.plus) d += u.segment<3>(3 * i).dot(fr.pull) / static_cast<double>(p.plus.size());
  for (int i : p.minus) d -= u.segment<3>(3 * i).dot(fr.pull) / static_cast<double>(p.minus.size());
  return d;
}

// Small-force limit: the minimiser's stretch at 0.25 and 0.5 pN (the beads' distance, and the
// axial diameter) against the linear response of the same network (Hessian at the rest
// shape), and the continuum estimate ln(D / a) / (2 pi mu)
// with the lattice shear modulus, which ignores bending: reported (README S7: the default
// membrane is bending-dominated, mu R^2 / kappa ~ 2, and far stiffer than the estimate).
TEST(Stretch, SmallForceStretchMatchesLinearElasticity) {
  const Cell c = make_cell(600, 1, 1);
  const auto frame = stretch::disc_frame(*c.topo, c.rest);
  const auto patches = stretch::contact_patches(c.rest, frame, 2.0);
  const auto r = stretch::stretch_series(*c.m, c.rest, frame, patches, {0.0, 0.5 * pN, 1.0 * pN}, quiet(),
                                         1e-4 * pN, 0.0, nullptr);
  // secant slopes at 0.5 and 1 pN and their Richardson extrapolation to F -> 0 (at smaller
  // forces the minimiser's residual, ~2e-5 pN against the softest mode's 7e-7 nN/um,
  // limits the accuracy). Measured: 0.201 / 0.2006 / 0.2015 against 0.1952 um/pN, 3.2 %
  // (unchanged with ftol_rel 1e-16 and the Hessian at h = 1e-4 or 1e-5 um): tolerance 5 %.
  const double s1 = (r.rows[1].bead_distance - r.rows[0].bead_distance) / (0.5 * pN);
  const double s2 = (r.rows[2].bead_distance - r.rows[0].bead_distance) / (1.0 * pN);
  const double s0 = 2 * s1 - s2;
  const double sa = (r.rows[1].axial - r.rows[0].axial) / (0.5 * pN);
  const double lin = hessian_axial_compliance(*c.m, r.shapes[0], patches, frame);
  const double flat = stretch::linear_axial_compliance(c.m->moduli().shear_modulus(),
                                                       r.rows[0].axial, 1.0);
  std::printf("residuals %.2g %.2g %.2g pN\n", r.rows[0].max_residual / pN, r.rows[1].max_residual / pN, r.rows[2].max_residual / pN);
  std::printf("d(bead distance)/dF: minimiser %.4g (0.5 pN), %.4g (1 pN), %.4g (F -> 0); Hessian linear response %.4g um/pN; "
              "d(axial)/dF %.4g; flat-membrane estimate %.4g um/pN (ratio axial / estimate %.3f)\n",
              s1 * pN, s2 * pN, s0 * pN, lin * pN, sa * pN, flat * pN, sa / flat);
  EXPECT_NEAR(sa / s1, 1.0, 0.1);  // the extent follows the beads
  EXPECT_NEAR(s0 / lin, 1.0, 0.05);
  EXPECT_NEAR(s1 / lin, 1.0, 0.05);
  EXPECT_GT(lin, 0);
}
