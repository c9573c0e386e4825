// Spring stretching/compression: E_S = 1/2 K_S sum (L - L0)^2.
#include <stdexcept>

#include "rbc/membrane_terms.hpp"

namespace rbc {
namespace {

class Stretching final : public MembraneTerm {
 public:
  Stretching(TopologyPtr t, StretchingParams p) : t_(std::move(t)), p_(std::move(p)) {
    if (p_.rest_length.size() != t_->edges.size())
      throw std::invalid_argument("stretching: one rest length per spring is required");
  }
  std::string name() const override { return "stretching"; }

  double energy(ConstPointsRef x) const override {
    double E = 0;
    for (size_t e = 0; e < t_->edges.size(); ++e) E += edge_energy(x, e);
    return E;
  }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    double E = 0;
    for (size_t e = 0; e < t_->edges.size(); ++e) {
      const auto [a, b] = t_->edges[e];
      const Eigen::Vector3d d = x.col(b) - x.col(a);
      const double L = d.norm(), dL = L - p_.rest_length[e];
      E += 0.5 * p_.K_S * dL * dL;
      const Eigen::Vector3d fb = -p_.K_S * dL / L * d;  // -dE/dx_b
      f.col(b) += fb;
      f.col(a) -= fb;
    }
    return E;
  }

  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    for (size_t e = 0; e < t_->edges.size(); ++e) {
      const double E = edge_energy(x, e);
      out[t_->edges[e][0]] += 0.5 * E;
      out[t_->edges[e][1]] += 0.5 * E;
    }
  }

 private:
  double edge_energy(ConstPointsRef x, size_t e) const {
    const double dL = (x.col(t_->edges[e][1]) - x.col(t_->edges[e][0])).norm() - p_.rest_length[e];
    return 0.5 * p_.K_S * dL * dL;
  }
  TopologyPtr t_;
  StretchingParams p_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_stretching(TopologyPtr topo, StretchingParams p) {
  return std::make_unique<Stretching>(std::move(topo), std::move(p));
}

}  // namespace rbc
