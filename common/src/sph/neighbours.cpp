#include "rbc/sph/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace rbc::sph {

CellGrid::CellGrid(const Box& box, double cell_size, Positions p) : box_(box) {
  const std::span<const double> c[3] = {p.x, p.y, p.z};
  for (int a = 0; a < 3; ++a) {
    double lo, hi;
    if (box.periodic[a]) {
      lo = box.lo[a];
      hi = box.hi[a];
      const double cells = std::floor((hi - lo) / cell_size);  // a double first, as below
      if (!(cells <= kMaxCellsPerAxis))
        throw std::runtime_error("periodic box length " + std::to_string(hi - lo) + " along axis " + std::to_string(a) +
                                 " needs more than " + std::to_string(kMaxCellsPerAxis) + " neighbour cells");
      nc_[a] = static_cast<int>(cells);
      if (nc_[a] < 3)
        throw std::invalid_argument("periodic box length " + std::to_string(hi - lo) + " along axis " +
                                    std::to_string(a) + " is shorter than 3 neighbour cells of " +
                                    std::to_string(cell_size));
    } else {
      lo = std::numeric_limits<double>::max();
      hi = std::numeric_limits<double>::lowest();
      for (double v : c[a]) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (c[a].empty()) lo = hi = 0;
      // counted as a double first: a particle far outside the domain (a blown-up step, a
      // corrupted checkpoint; fuzz_checkpoint found a position of 6e257 um after one step)
      // must not overflow the int nor ask for a grid far larger than the particles need
      const double cells = std::floor((hi - lo) / cell_size) + 1;
      if (!(cells <= kMaxCellsPerAxis))
        throw std::runtime_error("particles spread over " + std::to_string(hi - lo) + " um along axis " +
                                 std::to_string(a) + " (from " + std::to_string(lo) + " to " + std::to_string(hi) +
                                 "): more than " + std::to_string(kMaxCellsPerAxis) +
                                 " neighbour cells; a particle is far outside the domain (a run gone unstable?)");
      nc_[a] = std::max(1, static_cast<int>(cells));
      hi = lo + nc_[a] * cell_size;
    }
    lo_[a] = lo;
    inv_[a] = nc_[a] / (hi - lo);
  }
  const double total = double(nc_[0]) * nc_[1] * nc_[2];
  if (total > std::max(double(kMinCellBudget), kCellsPerParticle * double(p.size())))
    throw std::runtime_error("neighbour grid of " + std::to_string(nc_[0]) + " x " + std::to_string(nc_[1]) + " x " +
                             std::to_string(nc_[2]) + " cells for " + std::to_string(p.size()) +
                             " particles; a particle is far outside the domain (a run gone unstable?)");
  // axes by cell count, fewest first (ties: x before y before z), strides in that order
  std::array<int, 3> axes = {0, 1, 2};
  std::stable_sort(axes.begin(), axes.end(), [this](int a, int b) { return nc_[a] < nc_[b]; });
  int stride = 1;
  for (int a : axes) {
    stride_[a] = stride;
    stride *= nc_[a];
  }
  // counting sort of the particles by cell (stable)
  const size_t n = p.size();
  std::vector<std::uint32_t> cell(n);
  start_.assign(num_cells() + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    cell[i] = static_cast<std::uint32_t>(cell_of(p.x[i], p.y[i], p.z[i]));
    ++start_[cell[i] + 1];
  }
  for (int k = 0; k < num_cells(); ++k) start_[k + 1] += start_[k];
  order_.resize(n);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < n; ++i) order_[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
}

int CellGrid::cell_of(double x, double y, double z) const {
  const double v[3] = {x, y, z};
  int idx[3];
  for (int a = 0; a < 3; ++a) {
    // wrapped or clamped as a double first: a particle far outside the box (a blown-up run,
    // a corrupted checkpoint) must not overflow the int (fuzz_checkpoint found 3e145 um)
    double f = std::floor((v[a] - lo_[a]) * inv_[a]);
    if (box_.periodic[a]) f -= nc_[a] * std::floor(f / nc_[a]);
    f = std::clamp(f, 0.0, static_cast<double>(nc_[a] - 1));  // (NaN: std::clamp returns it; see below)
    idx[a] = f >= 0 ? static_cast<int>(f) : 0;
  }
  return idx[0] * stride_[0] + idx[1] * stride_[1] + idx[2] * stride_[2];
}

void VerletList::build(const Box& box, Positions p, std::span<const std::uint8_t> query,
                       std::span<const std::uint8_t> exclusive, bool half) {
  const size_t n = p.size();
  const double rl = radius_ + skin_, rl2 = rl * rl;
  CellGrid grid(box, rl, p);
  const auto& order = grid.order();
  const auto& start = grid.cell_start();
  const int ncell = grid.num_cells();
  auto is_excl = [&](std::uint32_t j) { return !exclusive.empty() && exclusive[j] != 0; };
  // Each cell's particles in cell order, the non-exclusive ones first (from start[c]) and the
  // exclusive ones after them (from wb[c]), each group in the order of the cell sort; with
  // their positions, so that a cell's candidates of one group are one contiguous run whose
  // distances are computed in one vectorised pass (with the cells' image shifts in place of a
  // minimum-image division per pair). fmax[c]: the largest index among c's non-exclusive
  // particles (-1: none), so that a half list skips a cell whose partners all precede i.
  // Periodic coordinates are brought into the box first (they are, for a state the solver
  // made; a foreign one must not lose neighbours).
  xs_.resize(n);
  ys_.resize(n);
  zs_.resize(n);
  ord_.resize(n);
  wb_.resize(static_cast<size_t>(ncell));
  fmax_.resize(static_cast<size_t>(ncell));
  double* __restrict xs = xs_.data();
  double* __restrict ys = ys_.data();
  double* __restrict zs = zs_.data();
  std::uint32_t* __restrict ord = ord_.data();
#pragma omp parallel for schedule(static, 256)
  for (int c = 0; c < ncell; ++c) {
    std::uint32_t w = start[c];
    std::int64_t top = -1;
    for (std::uint32_t k = start[c]; k < start[c + 1]; ++k)
      if (!is_excl(order[k])) {
        ord[w++] = order[k];
        top = std::max<std::int64_t>(top, order[k]);
      }
    wb_[c] = w;
    fmax_[c] = top;
    for (std::uint32_t k = start[c]; k < start[c + 1]; ++k)
      if (is_excl(order[k])) ord[w++] = order[k];
    for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const std::uint32_t j = ord[k];
      xs[k] = box.wrap_position(0, p.x[j]);
      ys[k] = box.wrap_position(1, p.y[j]);
      zs[k] = box.wrap_position(2, p.z[j]);
    }
  }
  // The run [k0, k1) of one cell against particle i, the kept partners appended to out: those
  // within the list radius with j >= jmin and j != i.
  auto pass = [&](double xi, double yi, double zi, double sx, double sy, double sz, std::uint32_t k0,
                  std::uint32_t k1, std::uint32_t i, std::uint32_t jmin, std::vector<std::uint32_t>& out) {
    constexpr std::uint32_t kChunk = 64;
    alignas(64) double d2[kChunk];
    for (; k0 < k1; k0 += kChunk) {
      const std::uint32_t m = std::min(kChunk, k1 - k0);
      const double* __restrict cx = xs + k0;
      const double* __restrict cy = ys + k0;
      const double* __restrict cz = zs + k0;
#pragma omp simd
      for (std::uint32_t q = 0; q < m; ++q) {
        const double dx = (xi - cx[q]) - sx, dy = (yi - cy[q]) - sy, dz = (zi - cz[q]) - sz;
        d2[q] = dx * dx + dy * dy + dz * dz;
      }
      // branch-free compaction: every candidate is written, the kept ones advance the end
      size_t w = out.size();
      out.resize(w + m);
      const std::uint32_t* __restrict oj = ord + k0;
      for (std::uint32_t q = 0; q < m; ++q) {
        const std::uint32_t j = oj[q];
        out[w] = j;
        w += static_cast<size_t>((d2[q] < rl2) & (j >= jmin) & (j != i));
      }
      out.resize(w);
    }
  };
  // Per particle, candidates from the 27 cells in a fixed order, each cell's in the order
  // above; the non-exclusive partners first, then the exclusive ones (for a non-exclusive
  // particle; an exclusive one lists no exclusive partner). Each thread scans a contiguous
  // range of particles into its own buffer, and the buffers are then copied in thread order:
  // every list is the same whatever the thread count.
  auto scan = [&](size_t i, std::vector<std::uint32_t>& buf, std::vector<std::uint32_t>& tail) {
    const double xi = box.wrap_position(0, p.x[i]), yi = box.wrap_position(1, p.y[i]),
                 zi = box.wrap_position(2, p.z[i]);
    const int c = grid.cell_of(xi, yi, zi);
    const bool excl = is_excl(static_cast<std::uint32_t>(i));
    const auto ii = static_cast<std::uint32_t>(i);
    // half lists: a pair of two non-exclusive particles under the smaller index
    const std::uint32_t jmin = half && !excl ? ii + 1 : 0;
    tail.clear();
    grid.for_each_neighbour_cell(c, [&](int nc, double sx, double sy, double sz) {
      if (start[nc] < wb_[nc] && fmax_[nc] >= std::int64_t(jmin))
        pass(xi, yi, zi, sx, sy, sz, start[nc], wb_[nc], ii, jmin, buf);
      if (!excl) pass(xi, yi, zi, sx, sy, sz, wb_[nc], start[nc + 1], ii, 0, tail);
    });
    const size_t nf = buf.size();
    buf.insert(buf.end(), tail.begin(), tail.end());
    return nf;
  };
  off_.assign(n + 1, 0);
  split_.assign(n, 0);
  bufs_.resize(static_cast<size_t>(omp_get_max_threads()));
  tails_.resize(bufs_.size());
#pragma omp parallel
  {
    const size_t nt = static_cast<size_t>(omp_get_num_threads()), t = static_cast<size_t>(omp_get_thread_num());
    const size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    // the buffers' storage is kept between builds, but each thread works on vectors of its own
    // stack: the vectors' headers side by side in bufs_ would share a cache line between the
    // threads, and every push would bounce it (measured: 2 threads slower than 1)
    std::vector<std::uint32_t> buf, tail;
    buf.swap(bufs_[t]);
    tail.swap(tails_[t]);
    buf.clear();
    for (size_t i = lo; i < hi; ++i) {
      const size_t before = buf.size();
      if (query[i]) split_[i] = static_cast<std::uint32_t>(scan(i, buf, tail) - before);
      off_[i + 1] = buf.size() - before;  // the count, for now
    }
#pragma omp barrier
#pragma omp single
    {
      for (size_t i = 0; i < n; ++i) off_[i + 1] += off_[i];
      idx_.resize(off_[n]);
    }
    std::copy(buf.begin(), buf.end(), idx_.begin() + static_cast<std::ptrdiff_t>(off_[lo]));
    buf.swap(bufs_[t]);
    tail.swap(tails_[t]);
  }
}

double max_displacement(const Box& box, Positions a, Positions b) {
  double m2 = 0;
#pragma omp parallel for reduction(max : m2)
  for (size_t i = 0; i < a.size(); ++i) {
    const double dx = box.wrap_delta(0, a.x[i] - b.x[i]);
    const double dy = box.wrap_delta(1, a.y[i] - b.y[i]);
    const double dz = box.wrap_delta(2, a.z[i] - b.z[i]);
    m2 = std::max(m2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(m2);
}

}  // namespace rbc::sph
