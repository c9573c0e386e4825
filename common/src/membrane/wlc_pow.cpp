// WLC-POW in-plane springs (Fedosov, Caswell & Karniadakis 2010): E = sum_e [U(l_e) - U(l0_e)],
// U the worm-like-chain energy plus the power-law repulsion, capped beyond x = 0.95
// (rbc/wlc_pow.hpp states the law, the shear-modulus relation and the cap).
#include "rbc/wlc_pow.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rbc/membrane_terms.hpp"
#include "rbc/units.hpp"

namespace rbc {
namespace {

constexpr double kX0 = 1.0 / kWlcPowLmaxPerL0;
static_assert(kWlcPowExponent == 2, "the energy's POW part below is written for m = 2");

// 1/(4(1-x)^2) - 1/4 + x: the WLC tension over k_BT/p
double wlc_shape(double x) { return 0.25 / ((1 - x) * (1 - x)) - 0.25 + x; }

}  // namespace

double thermal_energy(double temperature_K) { return kBoltzmann * temperature_K * units::J; }

WlcPowSpring::WlcPowSpring(double kBT, double p, double l0_)
    : kBT_over_p(kBT / p), l_max(kWlcPowLmaxPerL0 * l0_), k_p(0), l0(l0_) {
  if (!(kBT > 0) || !(p > 0) || !(l0_ > 0) || !std::isfinite(kBT_over_p) || !std::isfinite(l0_))
    throw std::invalid_argument("wlc-pow spring: k_BT, p and l0 must be positive and finite");
  k_p = kBT_over_p * wlc_shape(kX0) * l0 * l0;  // f(l0) = 0
}

double WlcPowSpring::raw_tension(double l) const {
  return kBT_over_p * wlc_shape(l / l_max) - k_p / (l * l);
}
double WlcPowSpring::raw_stiffness(double l) const {
  const double s = 1 - l / l_max;
  return kBT_over_p / l_max * (0.5 / (s * s * s) + 1) + 2 * k_p / (l * l * l);
}
double WlcPowSpring::raw_energy(double l) const {
  const double x = l / l_max;
  return kBT_over_p * l_max / 4 * (3 * x * x - 2 * x * x * x) / (1 - x) + k_p / l;
}

double WlcPowSpring::tension(double l) const {
  const double lc = kWlcPowCap * l_max;
  if (l <= lc) return raw_tension(l);
  return raw_tension(lc) + raw_stiffness(lc) * (l - lc);
}
double WlcPowSpring::stiffness(double l) const {
  const double lc = kWlcPowCap * l_max;
  return raw_stiffness(l <= lc ? l : lc);
}
double WlcPowSpring::energy(double l) const {
  const double lc = kWlcPowCap * l_max;
  if (l <= lc) return raw_energy(l);
  const double d = l - lc;
  return raw_energy(lc) + raw_tension(lc) * d + 0.5 * raw_stiffness(lc) * d * d;
}

double wlc_pow_shear_modulus(double kBT, double p, double l0) {
  return std::sqrt(3.0) / 4 * WlcPowSpring(kBT, p, l0).stiffness(l0);
}

double wlc_pow_shear_modulus_fedosov(double kBT, double p, double l0) {
  const WlcPowSpring s(kBT, p, l0);
  const double x0 = kX0, m = kWlcPowExponent;
  return std::sqrt(3.0) * kBT / (4 * p * s.l_max * x0) *
             (x0 / (2 * std::pow(1 - x0, 3)) - 1 / (4 * (1 - x0) * (1 - x0)) + 0.25) +
         std::sqrt(3.0) * s.k_p * (m + 1) / (4 * std::pow(l0, m + 1));
}

double wlc_pow_persistence_length(double mu0, double kBT, double l0) {
  if (!(mu0 > 0) || !std::isfinite(mu0))
    throw std::invalid_argument("wlc-pow: the shear modulus mu0 must be positive and finite");
  return wlc_pow_shear_modulus(kBT, 1.0, l0) / mu0;  // mu0 is proportional to 1/p
}

double mean_spring_length(const std::vector<double>& rest_length) {
  if (rest_length.empty()) throw std::invalid_argument("mean spring length of no springs");
  double s = 0;
  for (double l : rest_length) s += l;
  return s / static_cast<double>(rest_length.size());
}

namespace {

class WlcPow final : public MembraneTerm {
 public:
  WlcPow(TopologyPtr t, const WlcPowParams& p) : t_(std::move(t)) {
    if (p.rest_length.size() != t_->edges.size())
      throw std::invalid_argument("wlc-pow stretching: one rest length per spring is required");
    springs_.reserve(p.rest_length.size());
    for (double l0 : p.rest_length) {
      springs_.emplace_back(p.kBT, p.persistence_length, l0);
      rest_energy_.push_back(springs_.back().energy(l0));
    }
  }
  std::string name() const override { return "stretching"; }

  double energy(ConstPointsRef x) const override {
    double E = 0;
    for (size_t e = 0; e < springs_.size(); ++e) E += edge_energy(x, e);
    return E;
  }

  double add_forces(ConstPointsRef x, PointsRef f) const override {
    double E = 0;
    for (size_t e = 0; e < springs_.size(); ++e) {
      const auto [a, b] = t_->edges[e];
      const Eigen::Vector3d d = x.col(b) - x.col(a);
      const double L = d.norm();
      E += springs_[e].energy(L) - rest_energy_[e];
      const Eigen::Vector3d fb = -springs_[e].tension(L) / L * d;  // -dE/dx_b
      f.col(b) += fb;
      f.col(a) -= fb;
    }
    return E;
  }

  void add_node_energy(ConstPointsRef x, std::span<double> out) const override {
    for (size_t e = 0; e < springs_.size(); ++e) {
      const double E = edge_energy(x, e);
      out[t_->edges[e][0]] += 0.5 * E;
      out[t_->edges[e][1]] += 0.5 * E;
    }
  }

 private:
  double edge_energy(ConstPointsRef x, size_t e) const {
    const double L = (x.col(t_->edges[e][1]) - x.col(t_->edges[e][0])).norm();
    return springs_[e].energy(L) - rest_energy_[e];
  }
  TopologyPtr t_;
  std::vector<WlcPowSpring> springs_;
  std::vector<double> rest_energy_;
};

}  // namespace

std::unique_ptr<MembraneTerm> make_wlc_pow(TopologyPtr topo, WlcPowParams p) {
  return std::make_unique<WlcPow>(std::move(topo), p);
}

SpringStretch wlc_pow_max_stretch(const Topology& t, ConstPointsRef x, const std::vector<double>& rest_length) {
  if (rest_length.size() != t.edges.size())
    throw std::invalid_argument("wlc_pow_max_stretch: one rest length per spring is required");
  SpringStretch s;
  for (size_t e = 0; e < t.edges.size(); ++e) {
    const double xe = (x.col(t.edges[e][1]) - x.col(t.edges[e][0])).norm() / (kWlcPowLmaxPerL0 * rest_length[e]);
    if (e == 0 || xe > s.x) s = {e, xe};
  }
  return s;
}

}  // namespace rbc
