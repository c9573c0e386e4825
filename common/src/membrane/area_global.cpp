// Global area: E_A = 1/2 K_A ((A - A0)/A0)^2 A0.
#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc {
namespace {

class GlobalArea final : public MembraneTerm {
 public:
  GlobalArea(TopologyPtr t, GlobalAreaParams p) : t_(std::move(t)), p_(p) {}
  std::string name() const override { return "global_area"; }

  double energy(ConstPointsRef x) const override { return energy_of(surface_area(*t_, x)); }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    const double A = surface_area(*t_, x);
    const double c = p_.K_A * (A - p_.A0) / p_.A0;  // dE/dA
    for (const auto& tr : t_->triangles) geom::add_area_force(tr, x, c, f);
    return energy_of(A);
  }

  // Shared out in proportion to each node's area.
  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    const auto Ai = node_areas(*t_, x);
    double A = 0;
    for (double a : Ai) A += a;
    const double E = energy_of(A);
    for (size_t i = 0; i < Ai.size(); ++i) out[i] += E * Ai[i] / A;
  }

 private:
  double energy_of(double A) const { return 0.5 * p_.K_A * (A - p_.A0) * (A - p_.A0) / p_.A0; }
  TopologyPtr t_;
  GlobalAreaParams p_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_global_area(TopologyPtr topo, GlobalAreaParams p) {
  return std::make_unique<GlobalArea>(std::move(topo), p);
}

}  // namespace rbc
