#pragma once
// Red blood cells in the flow: membranes from a shapegen membrane file whose nodes are SPH
// particles (species membrane) carrying the membrane forces of common/'s Membrane (exactly the
// energy shapegen minimised), filled with cytoplasm particles, with plasma removed inside and
// within a clearance of each membrane.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "geometry.hpp"
#include "rbc/membrane.hpp"
#include "rbc/membrane_file.hpp"
#include "rbc/sph/box.hpp"
#include "rbc/sph/particles.hpp"

namespace rbc::flow {

struct CellPlacement {
  Eigen::Vector3d center;
  Eigen::Vector3d axis;   // direction the rest shape's symmetry axis is turned to
  double kb_scale = 1.0;    // factor on the membrane file's K_B (and kappa) for this cell
  double area_scale = 1.0;  // factor on the membrane file's area moduli K_a and K_A for this cell
};

struct CellSeedParams {
  double dp;
  double clearance;  // plasma / cytoplasm kept this far (um) from a membrane surface
  double rho_membrane, rho_cytoplasm;
};

// How a cell's cytoplasm was seeded (issue #9: contents as dense as the plasma).
struct CellSeedStats {
  size_t cytoplasm = 0;   // particles
  double fill_volume = 0; // volume they stand for: V_rest minus the membrane's inner half-shell (um^3)
  double mass_ratio = 0;  // their mass over rho_cytoplasm dp^3 (1: the plasma lattice's packing)
  double clearance = 0;   // the clearance used (um)
};

class Cells {
 public:
  // Throws std::invalid_argument for bad scaling factors.
  Cells(MembraneFileData file, std::vector<CellPlacement> placements);

  size_t count() const { return nodes_.size(); }
  int nodes_per_cell() const { return static_cast<int>(file_.topo.num_nodes); }
  const Membrane& membrane(size_t c = 0) const { return *membranes_[c]; }
  const MembraneFileData& file() const { return file_; }
  double rest_volume() const { return rest_volume_; }  // enclosed volume of the rest shape (um^3)

  // Node positions of every cell (rest shape, rotated and moved), before seeding.
  std::vector<Points> placed_shapes() const;
  // Checks the cells' distance to the wall and to each other (>= dp); throws with the distance
  // found. Adds membrane and cytoplasm particles and removes plasma inside / near membranes.
  void seed(sph::ParticleSet& p, const SurfaceQuery* wall, double channel_half_height, const CellSeedParams& sp);

  const std::vector<CellSeedStats>& seed_stats() const { return seed_stats_; }

  // The coupling of each membrane's enclosed volume V to the SPH volume of its contents V_c
  // (its cytoplasm's sum of m / rho plus half its membrane particles'; V_rest at rest density):
  // the potential 1/2 K ((V - V_c)/V_c)^2 V_c, K in internal pressure units (kPa); 0: off.
  // README, Cells: the discrete surface and the particles' volume would otherwise drift apart.
  void set_volume_coupling(double K) { coupling_K_ = K; }
  double volume_coupling() const { return coupling_K_; }
  // The SPH volume of each cell's contents (um^3).
  std::vector<double> content_volumes(const sph::ParticleSet& p) const;

  // Membrane forces (and the volume coupling) into p.fx/fy/fz (the solver's external-force hook).
  void apply_forces(sph::ParticleSet& p, const sph::Box& box);
  // Current node positions of cell c (unwrapped across periodic boundaries).
  Points positions(const sph::ParticleSet& p, const sph::Box& box, size_t c) const;
  void velocities(const sph::ParticleSet& p, size_t c, Points& v) const;
  // Particle ids of the nodes of cell c in mesh order (checkpoints store them).
  const std::vector<std::int64_t>& node_ids(size_t c) const { return nodes_[c]; }
  void set_node_ids(std::vector<std::vector<std::int64_t>> ids) { nodes_ = std::move(ids); }
  // Must be called after particles were re-ordered (rebuilds the id -> index map).
  void reindex(const sph::ParticleSet& p);
  // The particle index of node n of cell c (current after reindex).
  size_t index_of(size_t c, int n) const {
    return static_cast<size_t>(index_of_id_[static_cast<size_t>(nodes_[c][static_cast<size_t>(n)])]);
  }

 private:
  MembraneFileData file_;
  std::shared_ptr<const Topology> topo_;
  std::vector<CellPlacement> place_;
  std::vector<std::unique_ptr<Membrane>> membranes_;  // one per cell (its own K_B scale)
  std::vector<std::vector<std::int64_t>> nodes_;  // per cell: particle ids in mesh order
  std::vector<std::int64_t> index_of_id_;
  std::vector<std::pair<int, int>> unwrap_;  // (node, the node it is unwrapped next to), breadth first
  std::vector<Points> work_x_, work_f_;  // per cell: node positions and forces of the last step
  double rest_volume_ = 0;
  double coupling_K_ = 0;
  std::vector<CellSeedStats> seed_stats_;
};

}  // namespace rbc::flow
