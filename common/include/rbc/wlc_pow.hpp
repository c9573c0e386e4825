#pragma once
// WLC-POW in-plane springs (Fedosov, Caswell & Karniadakis 2010, Biophys J 98:2215; MODEL.md
// section 6, the `physiological` set), the alternative to the harmonic stretching term.
// Implemented in src/membrane/wlc_pow.cpp. Internal units (rbc/units.hpp): um, nN, nN um.
//
// Spring e with rest length l0_e, x = l / l_max, l_max = 2.2 l0_e, m = 2:
//   tension  f(l) = (k_BT/p) [1/(4(1-x)^2) - 1/4 + x] - k_p/l^m        (f > 0 pulls together)
//   energy   U(l) = (k_BT l_max / (4p)) (3x^2 - 2x^3)/(1-x) + k_p/((m-1) l^(m-1))   dU/dl = f
// k_p is per spring, k_p,e = (k_BT/p) [1/(4(1-x0)^2) - 1/4 + x0] l0_e^m, so f(l0_e) = 0: the
// reference is stress-free. The term's energy is sum_e [U(l_e) - U(l0_e)], zero on the
// reference like every other term's (the constant changes no force). p (the persistence
// length) is one value for the membrane, derived from the target small-strain shear modulus
// mu0 and the reference's mean spring length (wlc_pow_persistence_length).
//
// Linear elasticity of the network. A triangular network of springs with tension f(l) and no
// tension at the reference (f(l0) = 0) has, at small strain, the moduli of a harmonic network
// of spring constant k = f'(l0): mu = lambda = sqrt(3) k / 4 (area modulus K = lambda + mu =
// 2 mu, Poisson ratio 1/3). With f'(l) = (k_BT/(p l_max)) [1/(2(1-x)^3) + 1] + m k_p/l^(m+1):
//   mu0 = (sqrt(3) k_BT / (4 p l0)) [x0 (1/(2(1-x0)^3) + 1) + m (1/(4(1-x0)^2) - 1/4 + x0)]
// with x0 = l0/l_max = 1/2.2. This is Fedosov 2010's relation
//   mu0 = (sqrt(3) k_BT/(4 p l_max x0)) (x0/(2(1-x0)^3) - 1/(4(1-x0)^2) + 1/4)
//         + sqrt(3) k_p (m+1) / (4 l0^(m+1))
// exactly (the two differ by -sqrt(3) f(l0) / (4 l0), which is zero with k_p chosen as above;
// tested). Every spring has the same x0, so its stiffness k_e = f'(l0_e) is proportional to
// 1/l0_e; p comes from the mean l0. Measured (uniform pure shear of the reference sphere,
// tests/test_stretch.cpp): the mesh's mu / mu0 = 0.966 on 600 nodes, 1.015 on 954; the
// harmonic springs give sqrt(3) K_S / 4 times 0.970 and 1.034 on the same meshes, so the
// mesh's irregularity is most of the difference and the 1/l0 spread of the stiffness -0.5
// and -1.9 %.
//
// The l_max guard (a documented cap, not an exception). At x >= 1 the WLC energy is not
// defined. Beyond x_cap = kWlcPowCap = 0.95 (l = 2.09 l0) the spring's energy continues as its
// second-order Taylor expansion at x_cap: U(l_c) + f(l_c) d + f'(l_c) d^2 / 2, d = l - l_c, so
// the energy, the tension and the stiffness are continuous, the tension keeps rising
// (f(l_c) = 100.5 k_BT/p, against 2.4 k_BT/p at l = 1.5 l0; stiffness ~4000 k_BT/(p l_max)
// from there on) and every length
// has a finite energy. Why not an exception: both callers would lose it. NLopt's C++ wrapper
// turns an exception in the objective into a generic failure that shapegen reports as "line
// search gave up" (rest_shape.cpp), and an exception in flowsolver's cells loop (an OpenMP
// region) terminates the process without outputs or checkpoint; a minimiser's trial step
// beyond l_max is also legitimate and must see a large, finite energy to back off. A
// spring beyond x_cap is no longer physical: callers that must not reach it check
// wlc_pow_max_stretch (the flow criterion: the longest spring below l_max).
// Compression is not capped: the POW term, k_p / l, diverges as l -> 0.
#include <cstddef>
#include <memory>
#include <vector>

#include "rbc/mesh.hpp"

namespace rbc {

class MembraneTerm;
using TopologyPtr = std::shared_ptr<const Topology>;

inline constexpr double kWlcPowLmaxPerL0 = 2.2;  // l_max / l0, every spring
inline constexpr int kWlcPowExponent = 2;        // m of the POW term
inline constexpr double kWlcPowCap = 0.95;       // x beyond which the energy is quadratic
inline constexpr double kBoltzmann = 1.380649e-23;  // J/K (SI, exact)

// k_B T in internal units (nN um) for T in kelvin.
double thermal_energy(double temperature_K);

// One spring's law (the cap included); l0 its rest length.
struct WlcPowSpring {
  double kBT_over_p;  // nN
  double l_max;       // um
  double k_p;         // nN um^m
  double l0;          // um
  WlcPowSpring(double kBT, double p, double l0);
  double tension(double l) const;    // f(l) = dU/dl
  double stiffness(double l) const;  // f'(l)
  double energy(double l) const;     // U(l), not shifted (U(l0) != 0)
  // the uncapped law, defined for x < 1 (the cap's continuation uses them at x_cap)
  double raw_tension(double l) const;
  double raw_stiffness(double l) const;
  double raw_energy(double l) const;
};

// mu0 of the network for persistence length p and rest length l0 (nN/um): sqrt(3) f'(l0)/4.
double wlc_pow_shear_modulus(double kBT, double p, double l0);
// Fedosov 2010's expression of the same (with k_p such that f(l0) = 0): for the test.
double wlc_pow_shear_modulus_fedosov(double kBT, double p, double l0);
// p such that wlc_pow_shear_modulus(kBT, p, l0) = mu0 (mu0 is proportional to 1/p).
double wlc_pow_persistence_length(double mu0, double kBT, double l0);
double mean_spring_length(const std::vector<double>& rest_length);

struct WlcPowParams {
  double kBT;                       // nN um
  double persistence_length;        // p, um (one value for the membrane)
  std::vector<double> rest_length;  // l0 per spring, um
};
// Named "stretching" like the harmonic term: it is the membrane's in-plane spring energy in
// the energy breakdowns, the progress lines and the membrane file's energies.
std::unique_ptr<MembraneTerm> make_wlc_pow(TopologyPtr topo, WlcPowParams p);

// The most stretched spring: its index and x = l / l_max (l_max = 2.2 l0).
struct SpringStretch {
  std::size_t spring = 0;
  double x = 0;
};
SpringStretch wlc_pow_max_stretch(const Topology& t, ConstPointsRef x, const std::vector<double>& rest_length);

}  // namespace rbc
