// Discrete Helfrich bending (Juelicher): E_B = kappa/2 sum_i (2 H_i)^2 A_i with
// H_i = M_i / A_i, M_i = 1/4 sum_{e at i} L_e theta_e, A_i = 1/3 of the node's triangle areas.
// Equivalently E_B = 2 kappa sum_i M_i^2 / A_i.
#include <cmath>
#include <vector>

#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc {
namespace {

class HelfrichBending final : public MembraneTerm {
 public:
  HelfrichBending(TopologyPtr t, HelfrichBendingParams p) : t_(std::move(t)), p_(p) {}
  std::string name() const override { return "bending"; }

  double energy(ConstPointsRef x) const override {
    std::vector<double> M, A;
    curvature(x, M, A);
    double E = 0;
    for (size_t i = 0; i < M.size(); ++i) E += 2.0 * p_.kappa * M[i] * M[i] / A[i];
    return E;
  }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    using geom::Vec3;
    std::vector<double> M, A;
    curvature(x, M, A);
    std::vector<double> H(M.size());  // M_i / A_i
    double E = 0;
    for (size_t i = 0; i < M.size(); ++i) {
      H[i] = M[i] / A[i];
      E += 2.0 * p_.kappa * M[i] * H[i];
    }
    // dE = sum_i 4 kappa H_i dM_i - 2 kappa H_i^2 dA_i
    for (const Hinge& h : t_->hinges) {
      const Vec3 xi = x.col(h.i), xj = x.col(h.j), xk = x.col(h.k), xl = x.col(h.l);
      const Vec3 d = xj - xi;
      const double L = d.norm();
      const double th = geom::dihedral_angle(xi, xj, xk, xl);
      const double c = p_.kappa * (H[h.i] + H[h.j]);  // multiplies d(L theta)
      Vec3 gi, gj, gk, gl;
      geom::dihedral_angle_grad(xi, xj, xk, xl, gi, gj, gk, gl);
      const Vec3 dLdxj = d / L;
      f.col(h.i) -= c * (L * gi - th * dLdxj);
      f.col(h.j) -= c * (L * gj + th * dLdxj);
      f.col(h.k) -= c * L * gk;
      f.col(h.l) -= c * L * gl;
    }
    for (const auto& tr : t_->triangles) {
      const double c = -2.0 * p_.kappa * (H[tr[0]] * H[tr[0]] + H[tr[1]] * H[tr[1]] +
                                          H[tr[2]] * H[tr[2]]) / 3.0;  // multiplies dA_t
      geom::add_area_force(tr, x, c, f);
    }
    return E;
  }

  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    std::vector<double> M, A;
    curvature(x, M, A);
    for (size_t i = 0; i < M.size(); ++i) out[i] += 2.0 * p_.kappa * M[i] * M[i] / A[i];
  }

 private:
  void curvature(ConstPointsRef x, std::vector<double>& M, std::vector<double>& A) const {
    M.assign(t_->num_nodes, 0.0);
    for (const Hinge& h : t_->hinges) {
      const double L = (x.col(h.j) - x.col(h.i)).norm();
      const double m = 0.25 * L * geom::hinge_angle(h, x);
      M[h.i] += m;
      M[h.j] += m;
    }
    A = node_areas(*t_, x);
  }
  TopologyPtr t_;
  HelfrichBendingParams p_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_helfrich_bending(TopologyPtr topo, HelfrichBendingParams p) {
  return std::make_unique<HelfrichBending>(std::move(topo), p);
}

}  // namespace rbc
