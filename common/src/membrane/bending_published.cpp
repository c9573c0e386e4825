// Published bending form: E_B = 1/2 K_B sum_edges L tan^2((theta - theta0)/2), with L the
// current edge length and theta the signed angle between the two triangles' normals.
#include <cmath>
#include <stdexcept>

#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc {
namespace {

class PublishedBending final : public MembraneTerm {
 public:
  PublishedBending(TopologyPtr t, PublishedBendingParams p) : t_(std::move(t)), p_(std::move(p)) {
    if (p_.rest_angle.empty()) p_.rest_angle.assign(t_->hinges.size(), 0.0);
    if (p_.rest_angle.size() != t_->hinges.size())
      throw std::invalid_argument("published bending: one rest angle per edge is required");
  }
  std::string name() const override { return "bending"; }

  double energy(ConstPointsRef x) const override {
    double E = 0;
    for (size_t e = 0; e < t_->hinges.size(); ++e) E += hinge_energy(x, e);
    return E;
  }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    using geom::Vec3;
    double E = 0;
    for (size_t e = 0; e < t_->hinges.size(); ++e) {
      const Hinge& h = t_->hinges[e];
      const Vec3 xi = x.col(h.i), xj = x.col(h.j), xk = x.col(h.k), xl = x.col(h.l);
      const Vec3 d = xj - xi;
      const double L = d.norm();
      const double th = geom::dihedral_angle(xi, xj, xk, xl);
      const double tn = std::tan(0.5 * (th - p_.rest_angle[e]));
      E += 0.5 * p_.K_B * L * tn * tn;
      // dE = 1/2 K_B [tan^2 dL + L tan (1 + tan^2) dtheta]
      const double cL = 0.5 * p_.K_B * tn * tn;
      const double cT = 0.5 * p_.K_B * L * tn * (1.0 + tn * tn);
      Vec3 gi, gj, gk, gl;
      geom::dihedral_angle_grad(xi, xj, xk, xl, gi, gj, gk, gl);
      const Vec3 dLdxj = d / L;
      f.col(h.i) -= cT * gi - cL * dLdxj;
      f.col(h.j) -= cT * gj + cL * dLdxj;
      f.col(h.k) -= cT * gk;
      f.col(h.l) -= cT * gl;
    }
    return E;
  }

  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    for (size_t e = 0; e < t_->hinges.size(); ++e) {
      const double E = hinge_energy(x, e);
      out[t_->hinges[e].i] += 0.5 * E;
      out[t_->hinges[e].j] += 0.5 * E;
    }
  }

 private:
  double hinge_energy(ConstPointsRef x, size_t e) const {
    const Hinge& h = t_->hinges[e];
    const double L = (x.col(h.j) - x.col(h.i)).norm();
    const double tn = std::tan(0.5 * (geom::hinge_angle(h, x) - p_.rest_angle[e]));
    return 0.5 * p_.K_B * L * tn * tn;
  }
  TopologyPtr t_;
  PublishedBendingParams p_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_published_bending(TopologyPtr topo, PublishedBendingParams p) {
  return std::make_unique<PublishedBending>(std::move(topo), std::move(p));
}

}  // namespace rbc
