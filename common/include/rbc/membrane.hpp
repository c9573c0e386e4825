#pragma once
// The membrane model: reference state + moduli -> the list of energy terms. Used as the
// NLopt objective by shapegen and as the membrane force of every cell by flowsolver.
#include <memory>
#include <string>
#include <vector>

#include "rbc/membrane_terms.hpp"

namespace rbc {

enum class BendingForm { published, helfrich };
std::string to_string(BendingForm b);
// Throws std::invalid_argument naming the valid choices.
BendingForm parse_bending_form(const std::string& s);

// The in-plane spring term: harmonic (E_S of MODEL.md section 1, the `seed` set) or WLC-POW
// (rbc/wlc_pow.hpp, the `physiological` set of section 6).
enum class StretchingForm { harmonic, wlc_pow };
std::string to_string(StretchingForm s);  // "harmonic", "wlc-pow"
// Throws std::invalid_argument naming the valid choices.
StretchingForm parse_stretching_form(const std::string& s);

// Moduli in internal units (rbc/units.hpp). Defaults: MODEL.md section 4.
struct MembraneModuli {
  double K_S;    // nN/um
  double K_B;    // nN
  double K_a;    // nN/um
  double K_A;    // nN/um
  double K_V;    // kPa
  BendingForm bending = BendingForm::helfrich;
  double kappa_per_KB;  // um; kappa = kappa_per_KB * K_B (helfrich form)
  // In-plane springs. harmonic: K_S. wlc-pow: K_S unused; p from mu0, k_BT (temperature) and
  // the reference's mean spring length (wlc_pow_persistence_length).
  StretchingForm stretching = StretchingForm::harmonic;
  double mu0 = 6.3e-3;          // nN/um (6.3 uN/m, MODEL.md section 6); wlc-pow only
  double temperature = 310.0;   // K; wlc-pow only (k_BT)
  static MembraneModuli defaults();
  double kappa() const { return kappa_per_KB * K_B; }
  // The network's small-strain shear modulus (nN/um): sqrt(3) K_S / 4 (harmonic, the
  // equilateral lattice's value) or mu0 (wlc-pow, by construction on the mean spring length).
  double shear_modulus() const;
};

// The reference state: from the triangulated sphere (MODEL.md section 1).
struct MembraneReference {
  std::vector<double> spring_length;  // L_n0, um
  std::vector<double> triangle_area;  // A_n0, um^2
  std::vector<double> rest_angle;     // theta_n,rest of the rest shape (measure only), rad
  double A0 = 0;                      // sum of A_n0
  double V0 = 0;                      // reduced_volume * sphere mesh volume
  static MembraneReference from_sphere(const Topology& t, ConstPointsRef sphere,
                                       double reduced_volume);
};

struct EnergyBreakdown {
  std::vector<std::string> names;
  std::vector<double> values;
  double total = 0;
  double get(const std::string& name) const;
};

class Membrane {
 public:
  Membrane(TopologyPtr topo, MembraneReference ref, MembraneModuli moduli);

  const Topology& topology() const { return *topo_; }
  TopologyPtr topology_ptr() const { return topo_; }
  const MembraneReference& reference() const { return ref_; }
  const MembraneModuli& moduli() const { return moduli_; }
  const std::vector<std::unique_ptr<MembraneTerm>>& terms() const { return terms_; }

  double energy(ConstPointsRef x) const;
  EnergyBreakdown energies(ConstPointsRef x) const;
  // f = -dE/dx (overwritten). Returns the total energy; fills `parts` if given.
  double forces(ConstPointsRef x, PointsRef f, EnergyBreakdown* parts = nullptr) const;
  // Per-node energy divided by the node's area (nN um / um^2).
  std::vector<double> node_energy_density(ConstPointsRef x) const;

 private:
  TopologyPtr topo_;
  MembraneReference ref_;
  MembraneModuli moduli_;
  std::vector<std::unique_ptr<MembraneTerm>> terms_;
};

// kappa / K_B fixed once on the default 954-node, 3.1 um reference sphere by equating the
// published and Helfrich energies there (MODEL.md section 1). Computed, then cached.
double helfrich_kappa_per_KB();

}  // namespace rbc
