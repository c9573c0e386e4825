#include "rbc/membrane.hpp"

#include <cmath>
#include <stdexcept>

#include "rbc/units.hpp"

namespace rbc {

std::string to_string(BendingForm b) { return b == BendingForm::helfrich ? "helfrich" : "published"; }

BendingForm parse_bending_form(const std::string& s) {
  if (s == "helfrich") return BendingForm::helfrich;
  if (s == "published") return BendingForm::published;
  throw std::invalid_argument("unknown bending form '" + s + "'; valid: helfrich, published");
}

std::string to_string(StretchingForm s) { return s == StretchingForm::wlc_pow ? "wlc-pow" : "harmonic"; }

StretchingForm parse_stretching_form(const std::string& s) {
  if (s == "harmonic") return StretchingForm::harmonic;
  if (s == "wlc-pow") return StretchingForm::wlc_pow;
  throw std::invalid_argument("unknown stretching form '" + s + "'; valid: harmonic, wlc-pow");
}

double MembraneModuli::shear_modulus() const {
  return stretching == StretchingForm::wlc_pow ? mu0 : std::sqrt(3.0) * K_S / 4;
}

MembraneModuli MembraneModuli::defaults() {
  using namespace units;
  MembraneModuli m{};
  m.K_S = 1e-6 * N_per_m;
  m.K_B = 1e-10 * N;
  m.K_a = 3e-3 * N_per_m;
  m.K_A = 2e-3 * N_per_m;
  m.K_V = 50.0 * Pa;
  m.bending = BendingForm::helfrich;
  m.kappa_per_KB = helfrich_kappa_per_KB();
  return m;
}

MembraneReference MembraneReference::from_sphere(const Topology& t, ConstPointsRef sphere,
                                                 double reduced_volume) {
  MembraneReference r;
  r.spring_length = edge_lengths(t, sphere);
  r.triangle_area = triangle_areas(t, sphere);
  r.rest_angle.assign(t.hinges.size(), 0.0);
  for (double a : r.triangle_area) r.A0 += a;
  r.V0 = reduced_volume * enclosed_volume(t, sphere);
  return r;
}

double EnergyBreakdown::get(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return values[i];
  throw std::out_of_range("no energy term named " + name);
}

Membrane::Membrane(TopologyPtr topo, MembraneReference ref, MembraneModuli m)
    : topo_(std::move(topo)), ref_(std::move(ref)), moduli_(m) {
  if (m.stretching == StretchingForm::wlc_pow) {
    const double kBT = thermal_energy(m.temperature);
    const double p = wlc_pow_persistence_length(m.mu0, kBT, mean_spring_length(ref_.spring_length));
    terms_.push_back(make_wlc_pow(topo_, {kBT, p, ref_.spring_length}));
  } else {
    terms_.push_back(make_stretching(topo_, {m.K_S, ref_.spring_length}));
  }
  if (m.bending == BendingForm::published)
    terms_.push_back(make_published_bending(topo_, {m.K_B, {}}));  // theta_n0 = 0
  else
    terms_.push_back(make_helfrich_bending(topo_, {m.kappa()}));
  terms_.push_back(make_local_area(topo_, {m.K_a, ref_.triangle_area}));
  terms_.push_back(make_global_area(topo_, {m.K_A, ref_.A0}));
  terms_.push_back(make_volume(topo_, {m.K_V, ref_.V0}));
}

double Membrane::energy(ConstPointsRef x) const {
  double E = 0;
  for (const auto& t : terms_) E += t->energy(x);
  return E;
}

EnergyBreakdown Membrane::energies(ConstPointsRef x) const {
  EnergyBreakdown b;
  for (const auto& t : terms_) {
    b.names.push_back(t->name());
    b.values.push_back(t->energy(x));
    b.total += b.values.back();
  }
  return b;
}

double Membrane::forces(ConstPointsRef x, PointsRef f, EnergyBreakdown* parts) const {
  f.setZero();
  double E = 0;
  if (parts) *parts = EnergyBreakdown{};
  for (const auto& t : terms_) {
    const double e = t->add_forces(x, f);
    E += e;
    if (parts) {
      parts->names.push_back(t->name());
      parts->values.push_back(e);
    }
  }
  if (parts) parts->total = E;
  return E;
}

std::vector<double> Membrane::node_energy_density(ConstPointsRef x) const {
  std::vector<double> e(topo_->num_nodes, 0.0);
  for (const auto& t : terms_) t->add_node_energy(x, e);
  const auto Ai = node_areas(*topo_, x);
  for (size_t i = 0; i < e.size(); ++i) e[i] /= Ai[i];
  return e;
}

double helfrich_kappa_per_KB() {
  static const double c = [] {
    const SurfaceMesh s = make_sphere_mesh(954, 3.1);
    auto topo = std::make_shared<const Topology>(s.topo);
    const double Ep = make_published_bending(topo, {1.0, {}})->energy(s.x);
    const double Eh = make_helfrich_bending(topo, {1.0})->energy(s.x);
    return Ep / Eh;
  }();
  return c;
}

}  // namespace rbc
