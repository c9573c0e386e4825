#pragma once
// Weakly compressible SPH (MODEL.md section 2): continuity density with optional density
// diffusion, per-species linear equation of state, the momentum equation of MODEL.md with
// Morris viscosity, Adami generalised wall boundary, velocity-Verlet (kick-drift-kick)
// integration with CFL, viscous and force time-step limits, Verlet neighbour lists with a
// skin, particles re-sorted by cell at every list rebuild. OpenMP over particles with static
// schedules and per-thread accumulators summed in thread order: results are reproducible
// (bit for bit) for a given thread count, and differ only by rounding between counts.
#include <array>
#include <functional>
#include <type_traits>
#include <vector>

#include "rbc/sph/kernel.hpp"
#include "rbc/sph/neighbours.hpp"
#include "rbc/sph/particles.hpp"

namespace rbc::flow {

struct SpeciesProps {
  double rho0 = 1.025;              // rest density (pg/um^3)
  double mu = 1.0;                  // dynamic viscosity (kPa us = mPa s)
  std::array<double, 3> g{0, 0, 0};  // body acceleration (um/us^2)
};

struct SphParams {
  double dp = 0.4;       // particle spacing (um)
  double h = 0.52;       // smoothing length (um), 1.3 dp
  sph::KernelType kernel = sph::KernelType::wendland_c2;
  double c = 10.0;       // sound speed (um/us = m/s)
  double p_background = 0.0;  // kPa
  double delta = 0.1;    // density diffusion coefficient (0: none); acts only within one material of one cell
  bool diffusion_across = false;  // the earlier rule, for comparison: diffusion between every pair of fluid particles
  // true: delta-SPH (Antuono et al. 2010, 2012): the diffusion acts on rho_j - rho_i less the
  // part a linear density field explains, (G_i + G_j) . (r_j - r_i) / 2 with G the renormalised
  // density gradient over the same partners (density_gradients_with), so that a pressure
  // gradient gives no diffusion where the partners are cut off (a membrane, the plasma's edge).
  // false: Molteni & Colagrossi's term alone (the earlier rule).
  bool diffusion_correction = false;
  double cfl = 0.25;     // dt <= cfl h / (c + v_max)
  double visc = 0.17;    // dt <= visc h^2 / nu_max (README, Time step; viscous_bound())
  double force = 0.25;   // dt <= force sqrt(h / a_max)
  double skin = 0.15;    // neighbour-list skin as a fraction of h
  // Contact force between a membrane node and every non-wall particle that is not a node of
  // the same membrane, and between a membrane node and wall particles (README, Cells):
  //   a_i = contact * c^2 / dp * (m_j / (rho_plasma dp^3)) * (1 - r / r_c)^2 * r_ij / r,
  // equal and opposite on j (walls do not move); r_c = contact_range dp (fluid partners) or
  // contact_range_wall dp (walls). 0: off.
  double contact = 0.0;
  double contact_range = 0.5;
  double contact_range_wall = 1.0;
  // true: the contact with fluid partners is the membrane surface's (MembraneContact, outside
  // the pair loop); the pair loop keeps only the node-wall contact. false: node-based (the
  // earlier rule: it leaves a patch of each triangle uncovered at r_c 0.5 dp).
  bool contact_surface = false;
  bool mixed_precision = true;  // pair loop in float (positions relative to the box), totals and state in double
  // Viscosity above mu_explicit (> 0: sph.viscosity_substeps) is integrated apart from the pair
  // loop (viscous_substeps.cpp): each species' viscosity splits into min(mu, mu_explicit), in the
  // pair loop and the step's viscous limit, and the excess (the cytoplasm's over the plasma's),
  // advanced in sub-steps within each step. 0: every viscosity in the pair loop.
  double mu_explicit = 0;
  std::array<SpeciesProps, sph::kNumSpecies> species{};
};

// The part of viscosity mu that the pair loop and the step's viscous limit take (SphParams::mu_explicit;
// the rest is advanced in sub-steps, viscous_substeps.cpp).
inline double explicit_viscosity(double mu, double mu_explicit) {
  return mu_explicit > 0 && mu > mu_explicit ? mu_explicit : mu;
}

struct StepStats {
  double max_speed = 0, max_accel = 0, max_density_error = 0;
  bool finite = true;
};

class SphSolver {
 public:
  SphSolver(sph::ParticleSet& p, const sph::Box& box, const SphParams& prm);

  // Build the neighbour lists and compute the accelerations of the current state. With
  // `from_reference` (after a checkpoint is loaded) the lists come from the stored reference
  // positions without re-sorting and the stored accelerations are kept, so the run continues
  // exactly as the uninterrupted one.
  void initialize(bool from_reference);
  // Advances by one time step (chosen from the current state). Returns dt.
  double step();

  // Called after each drift, before forces: sets fx, fy, fz (e.g. membrane forces).
  std::function<void(sph::ParticleSet&)> external_forces;
  // Called after every re-sort with the permutation applied (new[k] = old[order[k]]).
  std::function<void(const std::vector<std::uint32_t>&)> on_reorder;
  // Called after every neighbour-list build (after on_reorder), with the reference positions x0
  // of that build in place (the surface contact gathers its candidates there).
  std::function<void()> on_lists;

  double time = 0;
  long steps = 0;
  long rebuilds = 0;
  double rebuild_seconds = 0;  // wall time in the list builds (re-sort, lists, hooks) of this process
  long substeps = 0;          // sub-steps of the excess viscosity, this process (mu_explicit)
  long substep_steps = 0;     // steps that had them
  double substep_seconds = 0;  // wall time in them, this process (the operator's builds: rebuild_seconds)
  size_t excess_pairs() const { return excess_.a.size(); }
  size_t excess_rows() const { return excess_.rows.size(); }
  double next_dt() const { return dt_; }
  // the next step's viscous number dt nu_max / h^2 (sph.viscous_number where the viscous limit sets dt)
  double step_viscous_number() const { return dt_ * nu_max() / (prm_.h * prm_.h); }
  const StepStats& stats() const { return stats_; }
  const SphParams& params() const { return prm_; }
  const sph::Box& box() const { return box_; }
  double pressure_of(double rho, std::uint8_t species) const {
    return prm_.c * prm_.c * (rho - prm_.species[species].rho0) + prm_.p_background;
  }

 private:
  void rebuild(bool sort);
  void compute_forces();
  // pair interactions in precision T with kernel Kern; periodic axes as template parameters
  // (the minimum-image correction costs nothing on the other axes)
  template <class T, class Kern>
  void interactions(const Kern& kern);
  template <class T, class Kern, bool PX, bool PY, bool PZ>
  void interactions_with(const Kern& kern);
  template <class T, class Kern, bool PX, bool PY, bool PZ>
  void wall_boundary_with(const Kern& kern);
  // kCells: the run has cells (membrane contact and per-group diffusion); without, those terms
  // are compiled out (plasma-only runs keep the plain loop)
  template <class T, class Kern, bool PX, bool PY, bool PZ, bool kCells>
  void fluid_rates_with(const Kern& kern);
  // delta-SPH's renormalised density gradients into grad_ (SphParams::diffusion_correction)
  template <class T, class Kern, bool PX, bool PY, bool PZ>
  void density_gradients_with(const Kern& kern);
  std::vector<double> grad_;  // 4 per fluid record (gx, gy, gz, 0), + the ghost: pg/um^4; all 0 when off
  std::vector<std::vector<double>> gacc_;  // per-thread accumulators of the gradient pass
  template <class T>
  void pack(bool walls);
  template <class T>
  void periods(T* L, T* hL) const;
  // The pair loops' own copy of the lists: a fluid particle's fluid partners, then its wall
  // partners; a wall's fluid partners. Each group is padded with the ghost index n (a record
  // far away, with zero fields: every term of it is exactly 0) to a whole number of kBlock (the
  // simd loops' lanes and the transposition's block), so the vectorised loops run without a
  // scalar remainder. Remade after every list build.
  void pad_lists();
  static constexpr int kBlock = 8;    // padding unit of the lists: records per transposed block
  template <class T>
  struct Packed;
  template <class T>
  static void gather_columns(const Packed<T>* pk, const std::uint32_t* J, int cnt, T* out);
  std::vector<std::uint64_t> poff_;   // CSR offsets, n + 1
  std::vector<std::uint32_t> pidx_;   // partners
  std::vector<std::uint32_t> pnf_;    // padded fluid-partner count of each list
  std::vector<std::uint8_t> near_membrane_;  // a membrane node or a particle with one among its fluid partners
  std::vector<std::uint64_t> work_;   // prefix sums of the fluid loop's work per particle
  size_t work_split(size_t k, size_t nt) const;
  // Per-particle data that the pair loop reads of its neighbours, packed in one record of 16
  // values aligned to a cache line (128 bytes in double, 64 in float) so that one neighbour
  // costs two cache lines (one in float) instead of a dozen scattered loads. Positions are
  // relative to the box's lower corner (float keeps ~1e-5 dp of resolution over the S2
  // capillary's 57 um).
  template <class T>
  struct alignas(64) Packed {
    T x, y, z;
    T vx, vy, vz;     // velocity for viscosity (walls: mirrored, Adami)
    T cvx, cvy, cvz;  // walls: velocity for continuity (their own); fluid: the species' body
                      // acceleration g (read by the wall boundary)
    T pr2;            // p / rho^2
    T Vg;             // walls: m / rho; fluid: the diffusion / contact group (diffusion_group)
    T mu;             // viscosity (walls: plasma's)
    T dev;            // (rho - rho0) for density diffusion; 0 for walls
    T m, rho, inv_rho;
  };
  static_assert(sizeof(Packed<double>) == 128 && sizeof(Packed<float>) == 64);
  std::vector<Packed<double>> pk_;
  std::vector<Packed<float>> pkf_;
  std::vector<std::vector<double>> acc_;  // per-thread accumulators of the pair loop
  std::vector<std::vector<float>> accf_;
  template <class T>
  std::vector<Packed<T>>& packed() {
    if constexpr (std::is_same_v<T, float>) return pkf_;
    else return pk_;
  }
  template <class T>
  std::vector<std::vector<T>>& accumulators() {
    if constexpr (std::is_same_v<T, float>) return accf_;
    else return acc_;
  }
  double choose_dt();
  double nu_max() const;  // the largest explicit kinematic viscosity of the species present (the viscous limit's)
  // species k's viscosity in the pair loop, and the excess integrated in sub-steps (mu_explicit)
  double mu_explicit_of(int k) const;
  double mu_excess_of(int k) const { return prm_.species[k].mu - mu_explicit_of(k); }
  std::array<double, sph::kNumSpecies> excess_table() const;

  // The excess viscosity's operator (viscous_substeps.cpp), made at every list build: the pairs
  // of positive excess (e_i + e_j > 0) from the half lists, fluid pairs then wall pairs, each
  // with its coefficient c = V_i V_j (e_i + e_j) |W'(r)| / r of the step; and its rows, the fluid
  // particles with such a pair, each listing its partners (both ways) and their pair.
  struct ExcessOperator {
    std::vector<std::uint32_t> a, b;   // the pairs (b a wall for the last ones)
    size_t fluid_pairs = 0;
    std::vector<double> esum;          // per pair: e_i + e_j
    std::vector<double> c;             // per pair
    std::vector<double> V;             // per particle: m / rho of the step
    std::vector<std::uint32_t> rows;   // their particles
    std::vector<std::uint64_t> off;    // rows.size() + 1; a row's fluid partners, then its walls
    std::vector<std::uint64_t> wall_off;  // per row: its first wall entry
    std::vector<std::uint32_t> col;    // a fluid partner's row, a wall's particle index
    std::vector<std::uint32_t> pair;   // the entry's pair
    std::vector<double> k;             // per entry: c / m_i of the step
    std::vector<double> wall_sum;      // per row: sum_w k_iw v_w (3), sum_w k_iw
    std::vector<double> u, start, next;  // per row (3 each): the sub-steps' velocities
    bool active = false;
  };
  ExcessOperator excess_;
  void build_excess_operator();
  // Adds to each row's acceleration (u - u0) / dt, u the velocities after the excess viscosity
  // acts alone for dt on u0 = v + dt a (walls' mirrored velocities held), in
  // m = ceil(dt max_i sum_j k_ij) explicit sub-steps: each one a convex combination, so stable.
  void excess_viscosity(double dt);

 public:
  double contact_k() const;  // the contact acceleration per unit partner mass at r = 0
  // The density gradient of particle i that delta-SPH's correction used at the last force
  // evaluation (pg/um^4; zero without SphParams::diffusion_correction).
  std::array<double, 3> density_gradient(size_t i) const {
    if (grad_.size() < 4 * (i + 1)) return {0, 0, 0};
    return {grad_[4 * i], grad_[4 * i + 1], grad_[4 * i + 2]};
  }

  // The group a fluid particle's density diffusion and contact force are decided by: 0 plasma,
  // c + 1 the cytoplasm of cell c, -(c + 1) the membrane of cell c. Diffusion acts only between
  // particles of one group; the contact force between a membrane node and any particle of
  // another group.
  static int diffusion_group(std::uint8_t species, std::int32_t cell);

  // Rates of change of each cell's SPH content volume (its cytoplasm's sum of m / rho plus half
  // its membrane particles'), split by cause, at the current state (a diagnostic: one scalar
  // pass over the lists, double precision). um^3/us.
  struct VolumeRates {
    double continuity = 0;        // the continuity equation (fluid and wall partners)
    double diffusion_own = 0;     // density diffusion between particles of one group of this cell
    double diffusion_across = 0;  // density diffusion with particles of other groups (0 by the rule above)
  };
  std::vector<VolumeRates> cell_volume_rates(size_t ncells) const;

  // The largest viscous number (dt = visc h^2 / nu_max) for which the explicit viscous step is
  // stable on the current particles by a Gershgorin bound of the discrete viscous operator
  // (viscous_bound.cpp): a sufficient condition, computed over the neighbour lists in double.
  double viscous_bound() const;

 private:

  sph::ParticleSet& p_;
  sph::Box box_;
  SphParams prm_;
  sph::Kernel kernel_;
  sph::VerletList list_;
  std::vector<std::uint8_t> query_;
  StepStats stats_;
  double dt_ = 0;
  std::array<bool, sph::kNumSpecies> present_{};
};

}  // namespace rbc::flow
