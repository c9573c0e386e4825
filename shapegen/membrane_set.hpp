#pragma once
// The named membrane parameter sets of MODEL.md section 6 (docs/model/membrane.md):
//   seed           the published model: harmonic springs, section 4's moduli, the reference
//                  from the sphere (the default: the paper's studies reproduce with it)
//   physiological  a red cell's membrane (Fedosov, Caswell & Karniadakis 2010): WLC-POW springs
//                  with mu0 = 6.3 uN/m, kappa = 2.4e-19 J (helfrich), K_A = 0.45 N/m,
//                  K_a = 0.03 N/m, K_V = 1e4 Pa, and a stress-free reference: the seed set's
//                  S0 discocyte (spring lengths, triangle areas, A0, V0 = V_rest)
// `membrane.model` selects one; a key given in the config file or by --set overrides the set's
// value of that key.
#include <ostream>
#include <string>
#include <vector>

#include "rbc/config.hpp"
#include "rbc/membrane.hpp"
#include "rest_shape.hpp"

namespace rbc::shapegen {

enum class MembraneSet { seed, physiological };
std::string to_string(MembraneSet s);
MembraneSet parse_membrane_set(const std::string& s);  // throws std::invalid_argument

struct SetValue {
  const char* key;
  config::Value value;
};
// The physiological set's values of the schema's membrane keys (the schema's units).
const std::vector<SetValue>& physiological_values();

// Resolves membrane.model into cfg: each key the set fixes takes the set's value unless it was
// given (file or --set). The resolved config, echoed into every output, then says what ran.
// Returns one line per given key whose value differs from the set's ("membrane.K_A = 0.002,
// given, instead of the physiological set's 0.45"): a study preset that pins the seed set's
// moduli would otherwise make a hybrid membrane without a word (shapegen prints them).
std::vector<std::string> apply_membrane_set(config::Config& cfg);

// The moduli of the config's membrane keys (after apply_membrane_set): kappa > 0 sets K_B =
// kappa / c (c = helfrich_kappa_per_KB(), the helfrich form's kappa per K_B).
MembraneModuli moduli_from_config(const config::Config& cfg);

// The stress-free reference of a shape (Fedosov 2010's stress-free model; Mirheo's
// stress_free): its spring lengths, triangle areas, A0 = its area, V0 = its volume, rest angles
// its own dihedral angles. Every in-plane, area and volume energy is zero on that shape.
MembraneReference stress_free_reference(const Topology& t, ConstPointsRef shape);

// The physiological set's first stage: the seed set's rest shape (the schema's seed moduli,
// helfrich bending, the sphere's reference with `reduced_volume`), minimised from the oblate
// start: the discocyte whose stress-free reference the set takes.
RestShapeResult seed_discocyte(const TopologyPtr& topo, const Points& sphere, double reduced_volume,
                               const MinimizerOptions& opt, std::ostream* progress);

}  // namespace rbc::shapegen
