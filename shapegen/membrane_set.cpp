#include "membrane_set.hpp"

#include <sstream>
#include <type_traits>
#include <variant>

#include <stdexcept>

#include "rbc/units.hpp"

namespace rbc::shapegen {

std::string to_string(MembraneSet s) { return s == MembraneSet::seed ? "seed" : "physiological"; }

MembraneSet parse_membrane_set(const std::string& s) {
  if (s == "seed") return MembraneSet::seed;
  if (s == "physiological") return MembraneSet::physiological;
  throw std::invalid_argument("membrane set '" + s + "': expected seed or physiological");
}

const std::vector<SetValue>& physiological_values() {
  // Fedosov, Caswell & Karniadakis 2010 (Biophys J 98:2215) and MODEL.md section 6; the area
  // moduli at the range's ends that keep the local term's explicit step above the flow's
  // (docs/model/membrane.md: the step limits of each term)
  static const std::vector<SetValue> v = {
      {"membrane.stretching", std::string("wlc-pow")},
      {"membrane.mu0", 6.3e-6},      // N/m
      {"membrane.bending", std::string("helfrich")},
      {"membrane.kappa", 2.4e-19},   // J
      {"membrane.K_A", 0.45},        // N/m
      {"membrane.K_a", 0.03},        // N/m
      {"membrane.K_V", 1e4},         // Pa
  };
  return v;
}

namespace {
std::string value_text(const config::Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using X = std::decay_t<decltype(x)>;
        std::ostringstream s;
        if constexpr (std::is_same_v<X, std::string>) s << '"' << x << '"';
        else if constexpr (std::is_same_v<X, bool>) s << (x ? "true" : "false");
        else s << x;
        return s.str();
      },
      v);
}
}  // namespace

std::vector<std::string> apply_membrane_set(config::Config& cfg) {
  std::vector<std::string> overridden;
  const MembraneSet set = parse_membrane_set(cfg.string("membrane.model"));
  if (set == MembraneSet::seed) return overridden;
  for (const auto& [key, value] : physiological_values()) {
    if (!cfg.is_set(key)) {
      cfg.resolve(key, value, "membrane.model = physiological");
      continue;
    }
    const config::Value given = std::holds_alternative<std::string>(value) ? config::Value(cfg.string(key))
                                                                           : config::Value(cfg.real(key));
    if (given != value)
      overridden.push_back(std::string(key) + " = " + value_text(given) + ", given, instead of the physiological set's " +
                           value_text(value));
  }
  return overridden;
}

MembraneModuli moduli_from_config(const config::Config& cfg) {
  using namespace units;
  MembraneModuli mod{};
  mod.K_S = cfg.real("membrane.K_S") * N_per_m;
  mod.K_a = cfg.real("membrane.K_a") * N_per_m;
  mod.K_A = cfg.real("membrane.K_A") * N_per_m;
  mod.K_V = cfg.real("membrane.K_V") * Pa;
  mod.bending = parse_bending_form(cfg.string("membrane.bending"));
  mod.stretching = parse_stretching_form(cfg.string("membrane.stretching"));
  mod.mu0 = cfg.real("membrane.mu0") * N_per_m;
  mod.kappa_per_KB = helfrich_kappa_per_KB();
  const double kappa = cfg.real("membrane.kappa") * J;
  mod.K_B = kappa > 0 ? kappa / mod.kappa_per_KB : cfg.real("membrane.K_B") * N;
  if (kappa > 0 && mod.bending != BendingForm::helfrich)
    throw config::ConfigError("key 'membrane.kappa': the published bending form takes K_B (membrane.K_B), not kappa; "
                              "set membrane.kappa = 0 or membrane.bending = \"helfrich\"");
  return mod;
}

MembraneReference stress_free_reference(const Topology& t, ConstPointsRef shape) {
  MembraneReference r = MembraneReference::from_sphere(t, shape, 1.0);  // lengths, areas, A0, V0 of the shape
  r.rest_angle = hinge_angles(t, shape);
  return r;
}

RestShapeResult seed_discocyte(const TopologyPtr& topo, const Points& sphere, double reduced_volume,
                               const MinimizerOptions& opt, std::ostream* progress) {
  const Membrane seed(topo, MembraneReference::from_sphere(*topo, sphere, reduced_volume), MembraneModuli::defaults());
  RestShapeResult r = minimize_rest_shape(seed, initial_shape(sphere, "oblate", reduced_volume), opt, progress);
  r.x.colwise() -= Eigen::Vector3d(r.x.rowwise().mean());
  return r;
}

}  // namespace rbc::shapegen
