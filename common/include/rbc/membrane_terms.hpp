#pragma once
// The five membrane energy terms of MODEL.md section 1 (plus the alternative Helfrich bending).
// One class per term, each with its parameter struct, implemented in its own file under
// src/membrane/. Energies and forces are in internal units (rbc/units.hpp).
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rbc/mesh.hpp"
#include "rbc/wlc_pow.hpp"  // the WLC-POW springs: the other in-plane term (MODEL.md section 6)

namespace rbc {

class MembraneTerm {
 public:
  virtual ~MembraneTerm() = default;
  virtual std::string name() const = 0;
  virtual double energy(ConstPointsRef x) const = 0;
  // f += -dE/dx (analytic). Returns the energy.
  virtual double add_forces(ConstPointsRef x, PointsRef f) const = 0;
  // e[i] += the share of the energy attributed to node i (sums to energy()).
  virtual void add_node_energy(ConstPointsRef x, std::span<double> e) const = 0;
};

using TopologyPtr = std::shared_ptr<const Topology>;

// E_S = 1/2 K_S sum_springs (L - L0)^2
struct StretchingParams {
  double K_S;
  std::vector<double> rest_length;  // per edge
};
std::unique_ptr<MembraneTerm> make_stretching(TopologyPtr topo, StretchingParams p);

// E_B = 1/2 K_B sum_edges L tan^2((theta - theta0)/2)  (published form, theta0 per edge)
struct PublishedBendingParams {
  double K_B;
  std::vector<double> rest_angle;  // per edge; MODEL.md: 0
};
std::unique_ptr<MembraneTerm> make_published_bending(TopologyPtr topo, PublishedBendingParams p);

// E_B = kappa/2 sum_nodes (2 H_i)^2 A_i, H_i = sum_{e at i} L_e theta_e / (4 A_i) (Juelicher)
struct HelfrichBendingParams {
  double kappa;
};
std::unique_ptr<MembraneTerm> make_helfrich_bending(TopologyPtr topo, HelfrichBendingParams p);

// E_a = 1/2 K_a sum_triangles ((A - A0)/A0)^2 A0
struct LocalAreaParams {
  double K_a;
  std::vector<double> rest_area;  // per triangle
};
std::unique_ptr<MembraneTerm> make_local_area(TopologyPtr topo, LocalAreaParams p);

// E_A = 1/2 K_A ((A - A0)/A0)^2 A0
struct GlobalAreaParams {
  double K_A;
  double A0;
};
std::unique_ptr<MembraneTerm> make_global_area(TopologyPtr topo, GlobalAreaParams p);

// E_V = 1/2 K_V ((V - V0)/V0)^2 V0
struct VolumeParams {
  double K_V;
  double V0;
};
std::unique_ptr<MembraneTerm> make_volume(TopologyPtr topo, VolumeParams p);

// Shared by terms and measures.
double surface_area(const Topology& t, ConstPointsRef x);
double enclosed_volume(const Topology& t, ConstPointsRef x);
std::vector<double> triangle_areas(const Topology& t, ConstPointsRef x);
std::vector<double> edge_lengths(const Topology& t, ConstPointsRef x);
std::vector<double> hinge_angles(const Topology& t, ConstPointsRef x);
// Node area A_i = 1/3 of the areas of the node's triangles.
std::vector<double> node_areas(const Topology& t, ConstPointsRef x);

}  // namespace rbc
