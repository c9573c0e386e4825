#pragma once
// Red blood cells in the flow: membranes from a shapegen membrane file whose nodes are SPH
// particles (species membrane) carrying the membrane forces of common/'s Membrane (exactly the
// energy shapegen minimised), filled with cytoplasm particles, with plasma removed inside and
// within a clearance of each membrane.
#include <memory>
#include <string>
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
  double kb_scale = 1.0;  // factor on the membrane file's K_B (and kappa) for this cell
};

struct CellSeedParams {
  double dp;
  double clearance;  // plasma / cytoplasm kept this far (um) from a membrane surface
  double rho_membrane, rho_cytoplasm;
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

  // Membrane forces into p.fx/fy/fz (the solver's external-force hook).
  void apply_forces(sph::ParticleSet& p, const sph::Box& box);
  // Current node positions of cell c (unwrapped across periodic boundaries).
  Points positions(const sph::ParticleSet& p, const sph::Box& box, size_t c) const;
  void velocities(const sph::ParticleSet& p, size_t c, Points& v) const;
  // Particle ids of the nodes of cell c in mesh order (checkpoints store them).
  const std::vector<std::int64_t>& node_ids(size_t c) const { return nodes_[c]; }
  void set_node_ids(std::vector<std::vector<std::int64_t>> ids) { nodes_ = std::move(ids); }
  // Must be called after particles were re-ordered (rebuilds the id -> index map).
  void reindex(const sph::ParticleSet& p);

 private:
  MembraneFileData file_;
  std::vector<CellPlacement> place_;
  std::vector<std::unique_ptr<Membrane>> membranes_;  // one per cell (its own K_B scale)
  std::vector<std::vector<std::int64_t>> nodes_;  // per cell: particle ids in mesh order
  std::vector<std::int64_t> index_of_id_;
  std::vector<Points> work_x_, work_f_;  // per cell: node positions and forces of the last step
  double rest_volume_ = 0;
};

}  // namespace rbc::flow
