#include "schema.hpp"

namespace rbc::shapegen {

const config::Schema& schema() {
  using namespace config;
  static const Schema s = [] {
    Schema s;
    s.add({"mesh.nodes", Type::integer, std::int64_t{954}, "", "Nodes of the triangulated sphere (at most 200000).",
           in_range(12, 200000, true, true), {}});
    s.add({"mesh.radius", Type::real, 3.1, "um", "Radius of the initial sphere (0.001 .. 1000 um).",
           in_range(1e-3, 1e3, true, true), {}});
    s.add({"membrane.model", Type::string, std::string("seed"), "",
           "Membrane parameter set: seed (the published model, MODEL.md section 4: the paper's studies) or "
           "physiological (a red cell: WLC-POW springs with membrane.mu0 = 6.3e-6 N/m, membrane.kappa = 2.4e-19 J, "
           "K_A 0.45 N/m, K_a 0.03 N/m, K_V 1e4 Pa, the stress-free reference taken from the seed set's discocyte; "
           "docs/model/membrane.md). A key given in the file or by --set overrides the set's value.",
           {}, {"seed", "physiological"}});
    s.add({"membrane.K_S", Type::real, 1e-6, "N/m", "Spring constant (stretching/compression).", positive(), {}});
    s.add({"membrane.K_B", Type::real, 1e-10, "N", "Bending constant (published form; helfrich uses kappa = c K_B).", positive(), {}});
    s.add({"membrane.K_a", Type::real, 3e-3, "N/m", "Local (per-triangle) area modulus.", positive(), {}});
    s.add({"membrane.K_A", Type::real, 2e-3, "N/m", "Global area modulus.", positive(), {}});
    s.add({"membrane.K_V", Type::real, 50.0, "N/m^2", "Volume penalty.", positive(), {}});
    s.add({"membrane.kappa", Type::real, 0.0, "J",
           "Bending modulus kappa of the helfrich form (0: kappa = c K_B, c fixed on the default sphere).",
           non_negative(), {}});
    s.add({"membrane.bending", Type::string, std::string("helfrich"), "", "Bending energy form.", {}, {"helfrich", "published"}});
    s.add({"membrane.stretching", Type::string, std::string("harmonic"), "",
           "In-plane springs: harmonic (membrane.K_S; the seed set) or wlc-pow (Fedosov 2010; membrane.mu0).", {},
           {"harmonic", "wlc-pow"}});
    s.add({"membrane.mu0", Type::real, 6.3e-6, "N/m",
           "Small-strain shear modulus of the wlc-pow springs (sets their persistence length with the mean rest length).",
           positive(), {}});
    s.add({"membrane.reduced_volume", Type::real, 0.6, "", "V0 / volume of the triangulated sphere.", in_range(0, 1, false, true), {}});
    s.add({"minimizer.start", Type::string, std::string("oblate"), "",
           "Start shape: the sphere squashed along z to V0 (oblate) or the sphere itself.", {}, {"oblate", "sphere"}});
    s.add({"minimizer.max_evaluations", Type::integer, std::int64_t{50000}, "", "Energy+gradient evaluations at most.", at_least(1), {}});
    s.add({"minimizer.ftol_rel", Type::real, 1e-13, "", "Stop when the relative energy change of an iteration is below this.", positive(), {}});
    s.add({"minimizer.xtol_abs", Type::real, 1e-9, "um", "Stop when no node moves more than this in an iteration.", positive(), {}});
    s.add({"minimizer.progress_every", Type::integer, std::int64_t{500}, "", "Evaluations between progress lines (0: quiet).", at_least(0), {}});
    s.add({"output.dir", Type::string, std::string("results/s0"), "", "Output directory (created).", {}, {}});
    s.add({"output.name", Type::string, std::string("rbc"), "", "Base name of the output files.", {}, {}});
    return s;
  }();
  return s;
}

}  // namespace rbc::shapegen
