// Local (per-triangle) area: E_a = 1/2 K_a sum_t ((A_t - A_t0)/A_t0)^2 A_t0.
#include <stdexcept>

#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc {
namespace {

class LocalArea final : public MembraneTerm {
 public:
  LocalArea(TopologyPtr t, LocalAreaParams p) : t_(std::move(t)), p_(std::move(p)) {
    if (p_.rest_area.size() != t_->triangles.size())
      throw std::invalid_argument("local area: one rest area per triangle is required");
  }
  std::string name() const override { return "local_area"; }

  double energy(ConstPointsRef x) const override {
    double E = 0;
    for (size_t f = 0; f < t_->triangles.size(); ++f) E += tri_energy(x, f);
    return E;
  }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    double E = 0;
    for (size_t t = 0; t < t_->triangles.size(); ++t) {
      const auto& tr = t_->triangles[t];
      const double A0 = p_.rest_area[t];
      const double dA = geom::triangle_area(x.col(tr[0]), x.col(tr[1]), x.col(tr[2])) - A0;
      E += 0.5 * p_.K_a * dA * dA / A0;
      geom::add_area_force(tr, x, p_.K_a * dA / A0, f);
    }
    return E;
  }

  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    for (size_t f = 0; f < t_->triangles.size(); ++f) {
      const double E = tri_energy(x, f) / 3.0;
      for (int v : t_->triangles[f]) out[v] += E;
    }
  }

 private:
  double tri_energy(ConstPointsRef x, size_t f) const {
    const auto& tr = t_->triangles[f];
    const double A0 = p_.rest_area[f];
    const double dA = geom::triangle_area(x.col(tr[0]), x.col(tr[1]), x.col(tr[2])) - A0;
    return 0.5 * p_.K_a * dA * dA / A0;
  }
  TopologyPtr t_;
  LocalAreaParams p_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_local_area(TopologyPtr topo, LocalAreaParams p) {
  return std::make_unique<LocalArea>(std::move(topo), std::move(p));
}

}  // namespace rbc
