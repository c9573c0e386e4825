// Membrane viscosity: Fedosov 2010's dissipative spring force (rbc/membrane_viscosity.hpp).
#include "rbc/membrane_viscosity.hpp"

#include <cmath>
#include <stdexcept>

namespace rbc {

MembraneViscosityParams membrane_viscosity_from_eta(double eta_m) {
  if (!(eta_m >= 0) || !std::isfinite(eta_m))
    throw std::invalid_argument("membrane viscosity: eta_m must be finite and not negative");
  const double gT = 12 * eta_m / (13 * std::sqrt(3.0));
  return {gT, gT / 3};
}

double membrane_viscosity_eta(const MembraneViscosityParams& p) {
  return std::sqrt(3.0) * p.gamma_T + std::sqrt(3.0) * p.gamma_C / 4;
}

double add_membrane_viscosity_forces(const Topology& t, ConstPointsRef x, ConstPointsRef v,
                                     const MembraneViscosityParams& p, PointsRef f) {
  if (x.cols() != t.num_nodes || v.cols() != t.num_nodes || f.cols() != t.num_nodes)
    throw std::invalid_argument("membrane viscosity: positions, velocities and forces need one column per node");
  double power = 0;
  for (const auto& [a, b] : t.edges) {
    const Eigen::Vector3d d = x.col(a) - x.col(b);
    const Eigen::Vector3d e = d / d.norm();
    const Eigen::Vector3d vab = v.col(a) - v.col(b);
    const double ve = vab.dot(e);
    const Eigen::Vector3d fa = -p.gamma_T * vab - p.gamma_C * ve * e;
    f.col(a) += fa;
    f.col(b) -= fa;
    power += p.gamma_T * vab.squaredNorm() + p.gamma_C * ve * ve;
  }
  return power;
}

}  // namespace rbc
