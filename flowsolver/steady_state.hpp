#pragma once
// When is a tank-treading cell steady (issue #36)? From one cell's sampled measures (the
// tank-treading rate, L/W seen along y, the shear-plane inclination), the mean over the last two
// tank-treading periods is compared with the mean over the two periods before the last one (the
// same window one period earlier): steady when each measure's mean changed by less than the
// tolerance (relative; the inclination's change also passes below 0.1 degree). The period is
// 2 pi / |mean rate| over the last two periods' worth of samples. A cell that tumbles (its
// inclination turns through more than 150 degrees within the windows) is never steady.
#include <string>
#include <vector>

namespace rbc::flow {

struct SteadySample {
  double time;         // ms
  double rate;         // rad/ms
  double lw;           // L/W seen along y
  double inclination;  // degrees
};

struct SteadyVerdict {
  bool steady = false;
  bool tumbling = false;   // the inclination turned through > 150 degrees in the windows
  double period = 0;       // ms (0: no rotation measured)
  double periods = 0;      // how many periods the samples span
  // the last two periods' means and their spread (max - min over the window)
  double rate = 0, lw = 0, inclination = 0;
  double rate_spread = 0, lw_spread = 0, inclination_spread = 0;
  double largest_change = 0;  // the largest relative change of a mean between the two windows
  std::string reason;         // why not steady (empty when steady)
};

// `samples` in time order. Needs samples over at least three periods.
SteadyVerdict tank_treading_steady(const std::vector<SteadySample>& samples, double tolerance);

}  // namespace rbc::flow
