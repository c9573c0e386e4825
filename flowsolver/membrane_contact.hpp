#pragma once
// Contact between membrane surfaces and particles (README, Cells, contact; issue #9): every
// fluid particle that is not a node of membrane c (plasma, the cytoplasm of any cell, the
// nodes of other membranes) is repelled from the *surface* of membrane c, i.e. from the
// nearest point of its triangles, not only from its nodes (a node-based contact of range
// 0.5 dp leaves a patch of every triangle uncovered: scripts/contact_coverage.py). With d the
// distance from particle i to the nearest point q of the surface,
//   F_i = m_i m_node k (1 - d / r_c)^2 (x_i - q) / d   for d < r_c, 0 beyond,
// k = contact c^2 / (dp rho_plasma dp^3) (SphSolver::contact_k, the node contact's constant),
// and the reaction -F_i goes to the nearest triangle's three nodes with the barycentric
// weights of q. F_i is minus the gradient of the potential phi(d(x_i)) (the distance to a
// closed triangulated surface is continuous, its gradient the unit vector from q) and the
// nodal reactions are that potential's gradient with respect to the node positions, so the
// term conserves momentum and angular momentum (F is along x_i - q) and energy.
//
// Candidates (particle, cell, triangle) are gathered at every neighbour-list build from the
// reference positions: the triangles within r_c + skin of the particle (each point moves at
// most skin / 2 until the next build, so a triangle closer than r_c at any step of the interval
// is among them), found through a grid of the box whose cells list the triangles whose bounding
// box, grown by r_c + skin, overlaps them: complete whatever the triangles' size (a cell's
// tongue pushed into a narrow neck stretches its edges to 2 um and more, beyond what the
// neighbour lists would reach through its nodes).
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "cells.hpp"
#include "rbc/sph/box.hpp"
#include "rbc/sph/particles.hpp"

namespace rbc::flow {

// The point of triangle (a, b, c) nearest to p and its barycentric weights (w[0] a + w[1] b +
// w[2] c); Ericson, Real-Time Collision Detection, section 5.1.5, by Voronoi regions. A
// degenerate triangle gives its nearest vertex.
struct NearestPoint {
  Eigen::Vector3d q;
  std::array<double, 3> w;
};
NearestPoint nearest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c);

class MembraneContact {
 public:
  // k: contact acceleration per unit partner mass at d = 0 (um/us^2/pg); range r_c (um); skin:
  // the neighbour lists' (they are rebuilt before any particle moved skin / 2).
  MembraneContact(const Cells& cells, const sph::Box& box, double k, double range, double skin);

  // After every list build (from the particles' reference positions x0 of that build; the
  // cells' index map must be current).
  void rebuild(const sph::ParticleSet& p);
  // Adds the contact forces to fx, fy, fz (after the membrane forces were set, which overwrite
  // the nodes' forces): the fluid particles' forces of the previous call are reset first.
  void add_forces(sph::ParticleSet& p);

  struct Stats {
    size_t candidates = 0;     // (particle, triangle) pairs of the current lists
    size_t active = 0;         // contacts in range at the last add_forces
    size_t max_active = 0;     // largest `active` since the start
    double min_distance = 0;   // smallest particle-surface distance in range since this process started (um; r_c if none; not checkpointed)
    double max_edge = 0;       // longest membrane edge at the last build (um)
  };
  const Stats& stats() const { return stats_; }

 private:
  struct Candidate {
    std::uint32_t particle;
    std::int32_t cell, triangle;
  };
  const Cells& cells_;
  sph::Box box_;
  double k_, rc_, skin_;
  std::vector<std::int32_t> owner_;       // particle index -> the cell whose node it is, else -1
  std::vector<std::uint32_t> corner_;     // particle index of each corner: 3 per triangle, cell after cell
  std::vector<Candidate> cand_;           // sorted by (particle, cell, triangle)
  std::vector<std::uint32_t> group_;      // start of each (particle, cell) run in cand_, + end
  std::vector<std::uint32_t> touched_;    // non-node particles whose force the last call set
  bool reset_all_ = true;                 // after a build (re-sort) or at the start: reset every fluid force
  Stats stats_;
};

}  // namespace rbc::flow
