#pragma once
// Neighbour search over plain position arrays: a cell-linked list (cells of the list radius
// or larger, periodic axes wrapped) that gives a particle ordering by cell, and Verlet lists
// (CSR) with a skin, rebuilt only when some particle moved more than half the skin.
#include <cstdint>
#include <span>
#include <vector>

#include "rbc/sph/box.hpp"

namespace rbc::sph {

struct Positions {
  std::span<const double> x, y, z;
  size_t size() const { return x.size(); }
};

class CellGrid {
 public:
  // Cells at least `cell_size` wide; periodic axes need at least 3 cells. Cells are numbered
  // with the axis of fewest cells fastest and the one of most cells slowest: particles sorted
  // by cell then sweep the long axis of a capillary, and the cells a sweep revisits (three
  // layers across the long axis) stay small enough for the core's cache.

  // Throws std::runtime_error when the particles (a walled axis) or the box (a periodic one)
  // need more than kMaxCellsPerAxis cells along an axis, or more cells in all than
  // max(kMinCellBudget, kCellsPerParticle x particles):
  // a particle far outside the domain (a run gone unstable, a corrupted state), not a scene.
  static constexpr double kMaxCellsPerAxis = 1 << 24, kMinCellBudget = 1 << 22, kCellsPerParticle = 64;
  CellGrid(const Box& box, double cell_size, Positions p);
  int num_cells() const { return nc_[0] * nc_[1] * nc_[2]; }
  int cell_of(double x, double y, double z) const;
  // Particles sorted by cell (stable): order()[k] is the k-th particle.
  const std::vector<std::uint32_t>& order() const { return order_; }
  const std::vector<std::uint32_t>& cell_start() const { return start_; }  // size num_cells + 1
  // Calls f(cell, sx, sy, sz) for the 27 cells around `c` (each once, periodic wrapped), in
  // a fixed order. (sx, sy, sz) is the image shift of that cell: for i in `c` and j in `cell`,
  // (x_i - x_j) - sx is the x displacement to the image of j beside c (0, or -L / +L where the
  // cell was wrapped across the low / high end of a periodic axis of length L). Where two
  // particles are closer than the cell size this is the minimum image, bit for bit the value
  // of Box::wrap_delta (d - L * nearbyint(d / L) with nearbyint = -1, 0 or 1).
  template <class F>
  void for_each_neighbour_cell(int c, F&& f) const;
  const std::array<int, 3>& dims() const { return nc_; }

 private:
  Box box_;
  std::array<int, 3> nc_{};
  std::array<int, 3> stride_{};  // cell index = sum of idx[a] * stride_[a]
  std::array<double, 3> lo_{}, inv_{};
  std::vector<std::uint32_t> order_, start_;
};

// Full (both directions) Verlet lists for the particles [0, n_query) against all particles.
class VerletList {
 public:
  // radius: interaction radius; skin: extra radius so the list stays valid while no particle
  // moved more than skin / 2.
  VerletList(double radius, double skin) : radius_(radius), skin_(skin) {}
  // Builds from the given positions (which must be the ones the caller keeps as reference).
  // Only particles with query[i] != 0 get a list (others get an empty one). Where
  // `exclusive` is given, a particle with exclusive[i] != 0 lists no j with exclusive[j] != 0
  // (walls need only their fluid neighbours).
  // With `half`, a pair of two non-exclusive particles is listed once, under the smaller index
  // (for loops that apply each pair force to both particles).
  // Each list holds its non-exclusive partners first, then its exclusive ones, each group in
  // a fixed order (the 27 cells around i in turn, each cell's particles in the order of the
  // cell sort), whatever the thread count; split(i) is the number of non-exclusive partners.
  void build(const Box& box, Positions p, std::span<const std::uint8_t> query,
             std::span<const std::uint8_t> exclusive = {}, bool half = false);
  std::span<const std::uint32_t> of(size_t i) const {
    return {idx_.data() + off_[i], idx_.data() + off_[i + 1]};
  }
  size_t split(size_t i) const { return split_[i]; }
  double radius() const { return radius_; }
  double skin() const { return skin_; }
  size_t pairs() const { return idx_.size(); }

 private:
  double radius_, skin_;
  std::vector<std::uint64_t> off_;
  std::vector<std::uint32_t> idx_;
  std::vector<std::uint32_t> split_;
  // scratch of build(), kept between builds (their pages stay mapped): the particles in cell
  // order (non-exclusive first in each cell) with their positions, where each cell's
  // exclusive ones begin, the largest non-exclusive index per cell, each thread's buffers
  std::vector<double> xs_, ys_, zs_;
  std::vector<std::uint32_t> ord_, wb_;
  std::vector<std::int64_t> fmax_;
  std::vector<std::vector<std::uint32_t>> bufs_, tails_;
};

// Largest minimum-image displacement between two position sets.
double max_displacement(const Box& box, Positions a, Positions b);

// ---- implementation of the template ----
template <class F>
void CellGrid::for_each_neighbour_cell(int c, F&& f) const {
  const int cx = (c / stride_[0]) % nc_[0], cy = (c / stride_[1]) % nc_[1], cz = (c / stride_[2]) % nc_[2];
  // the neighbour index along axis a and its image shift, or false where a walled axis ends
  auto along = [this](int a, int v, int& out, double& shift) {
    shift = 0;
    if (v < 0 || v >= nc_[a]) {
      if (!box_.periodic[a]) return false;
      shift = v < 0 ? -box_.length(a) : box_.length(a);
      v = (v + nc_[a]) % nc_[a];
    }
    out = v;
    return true;
  };
  int x, y, z;
  double sx, sy, sz;
  for (int dz = -1; dz <= 1; ++dz) {
    if (!along(2, cz + dz, z, sz)) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      if (!along(1, cy + dy, y, sy)) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        if (!along(0, cx + dx, x, sx)) continue;
        f(x * stride_[0] + y * stride_[1] + z * stride_[2], sx, sy, sz);
      }
    }
  }
}

}  // namespace rbc::sph
