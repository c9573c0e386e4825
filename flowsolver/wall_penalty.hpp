#pragma once
// The wall penalty (README, SPH "Wall penalty"): a repulsion of every fluid particle (plasma,
// cytoplasm, membrane nodes) that has gone past the wall surface, through its signed distance
// s to the surface (positive on the fluid side):
//   a = k (s / delta)^2 grad s   for s < 0,  0 on the fluid side,
// the gradient of the potential U(s) = k delta / 3 (-s / delta)^3 per unit mass (k: the
// acceleration at the depth delta). A particle on the fluid side feels nothing, so an
// ordinary flow, which the Adami wall keeps off the surface, is unchanged; the penalty holds
// the particles that the wall's pressure lets through (a plasma film squeezed between a
// membrane and the wall of a narrow neck, issue #9).
#include <cstdint>
#include <vector>

#include "rbc/sph/particles.hpp"
#include "wall_distance.hpp"

namespace rbc::flow {

class WallPenalty {
 public:
  // d: the wall's distance (not copied: it must outlive the penalty); accel: k (um/us^2, the
  // acceleration at the depth delta); depth: delta (um); margin (um): how far a particle may
  // move between two list builds (the candidates are chosen at a build)
  WallPenalty(const WallDistance& d, double accel, double depth, double margin);

  // Chooses the candidates at the reference positions x0 of a list build: the fluid particles
  // with s(x0) < margin.
  void rebuild(const sph::ParticleSet& p);
  // f += m a for the candidates (call after the forces are reset for this step).
  void add_forces(sph::ParticleSet& p) const;

  double acceleration(double s) const;  // |a| / |grad s| at distance s
  double potential(double s) const;     // U(s) per unit mass
  const WallDistance& distance() const { return d_; }
  size_t candidates() const { return cand_.size(); }

 private:
  const WallDistance& d_;
  double k_, delta_, margin_;
  std::vector<std::uint32_t> cand_;
  std::vector<std::uint8_t> near_;  // rebuild's scratch: particle i is a candidate
};

}  // namespace rbc::flow
