#pragma once
// The simulation box: bounds and which axes are periodic (minimum-image displacements).
#include <array>
#include <cmath>

namespace rbc::sph {

struct Box {
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::array<bool, 3> periodic{false, false, false};

  double length(int a) const { return hi[a] - lo[a]; }
  // Minimum image of a displacement component along axis a.
  double wrap_delta(int a, double d) const {
    if (!periodic[a]) return d;
    const double L = length(a);
    return d - L * std::nearbyint(d / L);
  }
  // Brings a coordinate back into [lo, hi) along periodic axes.
  double wrap_position(int a, double x) const {
    if (!periodic[a]) return x;
    const double L = length(a);
    double y = x - L * std::floor((x - lo[a]) / L);
    if (y >= hi[a]) y -= L;  // rounding at the upper edge
    return y;
  }
};

}  // namespace rbc::sph
