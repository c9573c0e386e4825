#include "steady_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace rbc::flow {
namespace {

struct Window {
  double rate = 0, lw = 0, inc = 0;
  double rate_min = 0, rate_max = 0, lw_min = 0, lw_max = 0, inc_min = 0, inc_max = 0;
  int n = 0;
};

// Means and ranges over the samples with lo <= time <= hi.
Window window(const std::vector<SteadySample>& s, double lo, double hi) {
  Window w;
  for (const auto& x : s) {
    if (x.time < lo || x.time > hi) continue;
    if (w.n == 0) {
      w.rate_min = w.rate_max = x.rate;
      w.lw_min = w.lw_max = x.lw;
      w.inc_min = w.inc_max = x.inclination;
    }
    w.rate += x.rate;
    w.lw += x.lw;
    w.inc += x.inclination;
    w.rate_min = std::min(w.rate_min, x.rate);
    w.rate_max = std::max(w.rate_max, x.rate);
    w.lw_min = std::min(w.lw_min, x.lw);
    w.lw_max = std::max(w.lw_max, x.lw);
    w.inc_min = std::min(w.inc_min, x.inclination);
    w.inc_max = std::max(w.inc_max, x.inclination);
    ++w.n;
  }
  if (w.n > 0) {
    w.rate /= w.n;
    w.lw /= w.n;
    w.inc /= w.n;
  }
  return w;
}

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

SteadyVerdict tank_treading_steady(const std::vector<SteadySample>& s, double tolerance) {
  SteadyVerdict v;
  if (s.size() < 3) {
    v.reason = "fewer than 3 samples";
    return v;
  }
  const double t0 = s.front().time, t1 = s.back().time;
  // the period from the mean rate over the last two periods: iterate from the whole span's
  // last half (a fixed point within a few rounds)
  double span = 0.5 * (t1 - t0);
  double rate = window(s, t1 - span, t1).rate;
  for (int it = 0; it < 8 && rate != 0; ++it) {
    const double T = 2 * std::numbers::pi / std::abs(rate);
    span = std::min(2 * T, t1 - t0);
    rate = window(s, t1 - span, t1).rate;
  }
  if (!(std::abs(rate) > 0) || !std::isfinite(rate)) {
    v.reason = "no rotation measured";
    return v;
  }
  v.period = 2 * std::numbers::pi / std::abs(rate);
  v.periods = (t1 - t0) / v.period;
  const Window last = window(s, t1 - 2 * v.period, t1), before = window(s, t1 - 3 * v.period, t1 - v.period);
  v.rate = last.rate;
  v.lw = last.lw;
  v.inclination = last.inc;
  v.rate_spread = last.rate_max - last.rate_min;
  v.lw_spread = last.lw_max - last.lw_min;
  v.inclination_spread = last.inc_max - last.inc_min;
  const Window both = window(s, t1 - 3 * v.period, t1);
  v.tumbling = both.inc_max - both.inc_min > 150.0;
  if (v.periods < 3) {
    v.reason = fmt("the samples span %.2f periods of %.4g ms, 3 are needed", v.periods, v.period);
    return v;
  }
  if (v.tumbling) {
    v.reason = fmt("tumbling: the inclination turned through %.0f degrees", both.inc_max - both.inc_min);
    return v;
  }
  const double d_rate = std::abs(last.rate - before.rate) / std::abs(last.rate);
  const double d_lw = std::abs(last.lw - before.lw) / std::abs(last.lw);
  const double d_inc_abs = std::abs(last.inc - before.inc);
  const double d_inc = d_inc_abs <= 0.1 ? 0.0 : d_inc_abs / std::max(std::abs(last.inc), 1e-12);
  v.largest_change = std::max({d_rate, d_lw, d_inc});
  if (v.largest_change >= tolerance) {
    v.reason = fmt("the two-period means changed by up to %.3g %% (tolerance %.3g %%)", 100 * v.largest_change,
                   100 * tolerance);
    return v;
  }
  v.steady = true;
  return v;
}

}  // namespace rbc::flow
