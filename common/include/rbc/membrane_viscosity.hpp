#pragma once
// Membrane viscosity: the dissipative spring force of Fedosov, Caswell & Karniadakis 2010
// (Biophys J 98:2215), an option of the `physiological` set (MODEL.md section 6). Not an
// energy term (it depends on the velocities), so not a MembraneTerm; implemented in
// src/membrane/viscosity.cpp. Not yet called by flowsolver (issue #31, item 4: the coupling,
// its effect in S1/S2 and its time-step limit are still to do).
//
// For each spring (a, b), v_ab = v_a - v_b, e_ab = (x_a - x_b) / |x_a - x_b|:
//   F_a = -gamma_T v_ab - gamma_C (v_ab . e_ab) e_ab,   F_b = -F_a
// so the relative velocity's component along the spring is damped by gamma_T + gamma_C and
// the component normal to it by gamma_T. The forces of each spring are equal and opposite
// (momentum is conserved) and vanish for a rigid translation. The gamma_T part is not central:
// it exerts a torque and damps a rigid rotation too (as in Fedosov 2010; a rotation's relative
// velocities are normal to the springs); only gamma_C conserves angular momentum.
// The membrane's 2D shear viscosity (Fedosov 2010): eta_m = sqrt(3) gamma_T + sqrt(3) gamma_C / 4,
// with gamma_C = gamma_T / 3 (Fedosov's choice): gamma_T = 12 eta_m / (13 sqrt(3)).
// Internal units: gamma and eta_m in nN us / um (1 N s/m = 1e9 nN us/um, units::N * units::s / units::m).
#include "rbc/mesh.hpp"

namespace rbc {

struct MembraneViscosityParams {
  double gamma_T;  // nN us/um
  double gamma_C;  // nN us/um
};
// gamma_T and gamma_C = gamma_T / 3 from eta_m (nN us/um); throws unless eta_m >= 0 and finite.
MembraneViscosityParams membrane_viscosity_from_eta(double eta_m);
// eta_m = sqrt(3) gamma_T + sqrt(3) gamma_C / 4
double membrane_viscosity_eta(const MembraneViscosityParams& p);

// f += the dissipative forces of every spring at positions x and velocities v (um/us).
// Returns the dissipated power sum_springs [gamma_T |v_ab|^2 + gamma_C (v_ab . e_ab)^2] >= 0
// (nN um/us), which is -sum_i F_i . v_i.
double add_membrane_viscosity_forces(const Topology& t, ConstPointsRef x, ConstPointsRef v,
                                     const MembraneViscosityParams& p, PointsRef f);

}  // namespace rbc
