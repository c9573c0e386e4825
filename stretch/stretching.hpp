#pragma once
// S7, optical-tweezers stretching of one membrane (issue #14): two bead contacts at the ends
// of a diameter in the plane of the disc, a total force F pulling them apart, the membrane
// energy minimised with the beads' work included. No fluid.
#include <string>
#include <vector>

#include "rbc/membrane.hpp"
#include "rest_shape.hpp"

namespace rbc::stretch {

// Directions of a disc-shaped rest shape: `pull` (the force axis, in the disc plane),
// `across` (in the disc plane, perpendicular to pull) and `normal` (the disc's symmetry axis).
struct Frame {
  Eigen::Vector3d center, pull, across, normal;
};
// The disc axis is the principal axis of least extent (analyse_disc); `pull` is the global x
// axis projected into the disc plane (y where x is nearly along the normal).
Frame disc_frame(const Topology& t, ConstPointsRef rest);

// The nodes under each bead: within contact_diameter / 2 (Euclidean) of the extreme node along
// +pull (plus) and along -pull (minus). Throws std::invalid_argument if the two overlap.
struct Patches {
  std::vector<int> plus, minus;
};
Patches contact_patches(ConstPointsRef rest, const Frame& f, double contact_diameter);

// Equal shares F / n of the total force on each of a patch's n nodes, +pull on plus, -pull on
// minus: potential E = -(F / n+) sum_plus x.pull + (F / n-) sum_minus x.pull (zero net force).
class BeadLoad final : public shapegen::ExternalLoad {
 public:
  BeadLoad(Patches p, const Eigen::Vector3d& pull, double force);
  double add(ConstPointsRef x, PointsRef f) const override;
  // The load's force alone (for the outputs).
  Points force_field(int nodes) const;

 private:
  Patches p_;
  Eigen::Vector3d pull_;
  double force_;
};

struct StretchRow {
  double force = 0;       // nN
  double axial = 0;       // um: largest extent along pull
  double transverse = 0;  // um: largest extent across pull (sampled every degree around it)
  double bead_distance = 0;  // um: distance along pull between the two patches' centroids
  double area_ratio = 0, volume_ratio = 0;
  EnergyBreakdown energy;    // membrane terms only
  int evaluations = 0;
  std::string stop_reason;
  double max_residual = 0;   // largest |membrane + bead force| on a node at the returned shape, nN
};

struct StretchResult {
  std::vector<StretchRow> rows;
  std::vector<Points> shapes;  // one per force
};

// One minimisation per force, in the given order, each from the previous force's shape (the
// first from `rest`, taken as the shape at `previous_force`). Each is restarted until the
// largest net force on a node is at most force_tol (nN); where a step does not get there it is
// split in halves (continuation, at most 6 levels), all within opt.max_evaluations per force;
// the row's max_residual says what was reached.
StretchResult stretch_series(const Membrane& m, ConstPointsRef rest, const Frame& frame, const Patches& patches,
                             const std::vector<double>& forces, const shapegen::MinimizerOptions& opt,
                             double force_tol, double previous_force, std::ostream* progress);

// Forces 0, F_max / steps, ..., F_max (steps + 1 values).
std::vector<double> force_list(double force_max, int steps);

// Small-force linear-elastic estimate (README "S7"): each of the disc's two faces a flat,
// area-incompressible 2D elastic disc of shear modulus mu carrying F / 2, loaded at the ends of
// a diameter D over contacts of radius a (a << D). The Flamant point-load solution integrated
// along the loaded diameter gives dD = (F / (2 pi mu)) ln(D / a):
// d(axial)/dF = ln(D / a) / (2 pi mu).
double linear_axial_compliance(double mu, double axial, double contact_radius);

}  // namespace rbc::stretch
