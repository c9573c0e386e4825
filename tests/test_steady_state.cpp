// The tank-treading steady-state rule (steady_state.hpp) on synthetic series with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "steady_state.hpp"

using rbc::flow::SteadySample;
using rbc::flow::tank_treading_steady;

namespace {

// A cell tank-treading at rate w (rad/ms) whose L/W and inclination relax as exp(-t / tau) to
// (2, 12 degrees), with a wobble of relative amplitude `wobble` at twice the tank-treading
// frequency (the membrane's material going round a cell of non-uniform shape), sampled every dt.
std::vector<SteadySample> relaxing(double w, double tau, double wobble, double t_end, double dt) {
  std::vector<SteadySample> s;
  for (double t = 0; t <= t_end + 1e-12; t += dt) {
    const double e = std::exp(-t / tau), osc = 1 + wobble * std::sin(2 * std::abs(w) * t);
    s.push_back({t, w * osc, (2.0 + 0.8 * e) * osc, 12.0 + 20.0 * e});
  }
  return s;
}

}  // namespace

TEST(SteadyState, RelaxingTankTreaderIsSteadyOnlyOnceTheMeansSettle) {
  const double w = -2.0, T = 2 * std::numbers::pi / 2.0;  // period 3.14 ms
  // 2.5 periods: too short to judge
  auto v = tank_treading_steady(relaxing(w, 2.0, 0.02, 2.5 * T, 0.01), 0.01);
  EXPECT_FALSE(v.steady);
  EXPECT_NEAR(v.period, T, 0.01 * T);
  EXPECT_NE(v.reason.find("3 are needed"), std::string::npos) << v.reason;
  // 4 periods with tau = 2 ms: the inclination's two-period mean still changes by ~14 %
  v = tank_treading_steady(relaxing(w, 2.0, 0.02, 4 * T, 0.01), 0.01);
  EXPECT_FALSE(v.steady) << v.largest_change;
  EXPECT_GT(v.largest_change, 0.01);
  EXPECT_NE(v.reason.find("changed by up to"), std::string::npos) << v.reason;
  // 12 periods: e^-(12 T / tau) is ~1e-8, the wobble averages out over whole periods
  v = tank_treading_steady(relaxing(w, 2.0, 0.02, 12 * T, 0.01), 0.01);
  EXPECT_TRUE(v.steady) << v.reason;
  EXPECT_NEAR(v.period, T, 0.005 * T);
  EXPECT_NEAR(v.periods, 12.0, 0.1);
  EXPECT_NEAR(v.lw, 2.0, 0.01);
  EXPECT_NEAR(v.inclination, 12.0, 0.01);
  EXPECT_NEAR(v.rate, w, 0.01 * std::abs(w));
  EXPECT_NEAR(v.lw_spread, 2 * 0.02 * 2.0, 0.01);  // the wobble's range
  EXPECT_FALSE(v.tumbling);
}

TEST(SteadyState, TumblingAndStillCellsAreNeverSteady) {
  // tumbling: the inclination turns through 180 degrees (wrapping at +-90), the rate is the
  // body's rotation
  std::vector<SteadySample> s;
  for (double t = 0; t <= 40; t += 0.01) {
    double th = std::fmod(90.0 - 30.0 * t, 180.0);
    if (th < -90) th += 180;
    s.push_back({t, -0.52, 1.5, th});
  }
  auto v = tank_treading_steady(s, 0.01);
  EXPECT_FALSE(v.steady);
  EXPECT_TRUE(v.tumbling);
  EXPECT_NE(v.reason.find("tumbling"), std::string::npos) << v.reason;
  // no rotation: no period, not steady
  std::vector<SteadySample> still;
  for (double t = 0; t <= 5; t += 0.01) still.push_back({t, 0.0, 1.0, 0.0});
  v = tank_treading_steady(still, 0.01);
  EXPECT_FALSE(v.steady);
  EXPECT_EQ(v.period, 0.0);
  EXPECT_EQ(v.reason, "no rotation measured");
  EXPECT_FALSE(tank_treading_steady({}, 0.01).steady);
}
