// Volume: E_V = 1/2 K_V ((V - V0)/V0)^2 V0, V = sum_t (1/6) a . (b x c).
#include "rbc/geometry.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc {
namespace {

class Volume final : public MembraneTerm {
 public:
  Volume(TopologyPtr t, VolumeParams p) : t_(std::move(t)), p_(p) {}
  std::string name() const override { return "volume"; }

  double energy(ConstPointsRef x) const override { return energy_of(enclosed_volume(*t_, x)); }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    const double V = enclosed_volume(*t_, x);
    const double c = p_.K_V * (V - p_.V0) / p_.V0;  // dE/dV
    const Eigen::Vector3d o = x.col(0);             // same origin as enclosed_volume
    for (const auto& tr : t_->triangles) {
      const Eigen::Vector3d a = x.col(tr[0]) - o, b = x.col(tr[1]) - o, d = x.col(tr[2]) - o;
      // The closed surface's volume does not depend on the origin, so moving it with node 0
      // adds nothing to the gradient.
      f.col(tr[0]) -= c * b.cross(d) / 6.0;
      f.col(tr[1]) -= c * d.cross(a) / 6.0;
      f.col(tr[2]) -= c * a.cross(b) / 6.0;
    }
    return energy_of(V);
  }

  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    const double E = energy_of(enclosed_volume(*t_, x)) / static_cast<double>(t_->num_nodes);
    for (auto& v : out) v += E;
  }

 private:
  double energy_of(double V) const { return 0.5 * p_.K_V * (V - p_.V0) * (V - p_.V0) / p_.V0; }
  TopologyPtr t_;
  VolumeParams p_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_volume(TopologyPtr topo, VolumeParams p) {
  return std::make_unique<Volume>(std::move(topo), p);
}

}  // namespace rbc
