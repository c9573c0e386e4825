// S1: one RBC in linear shear flow (the shear channel with moving plates), quick preset.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "rbc/membrane_file.hpp"
#include "rbc/units.hpp"
#include "rest_shape.hpp"
#include "cells_support.hpp"
#include "runner.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {

std::string tmpdir(const std::string& name) { return test::fresh_dir("rbc_shear_", name); }
const std::string& membrane_file() { return test::quick_membrane_file(); }

const std::string kQuickScene = std::string(RBC_SOURCE_DIR) + "/pipelines/s1/s1_quick.toml";

}  // namespace

TEST(ShearChannel, ShearStressSetsPlateSpeedAndStrainSetsEndTime) {
  std::ostringstream log;
  sph::ParticleSet p;
  const auto cfg = config::Config::load(flow::schema(), kQuickScene,
                                        {"cells.layout=none", "channel.shear_stress=2.5", "run.end_strain=4"});
  const auto sc = flow::build_scene(cfg, false, p, log);
  // tau = 2 v mu / H: v = 2.5 Pa x 14 um / (2 x 1e-3 Pa s) = 0.0175 m/s; shear rate 2500 1/s
  EXPECT_NEAR(sc.channel->plate_velocity, 0.0175, 1e-12);
  EXPECT_NEAR(sc.shear_rate() * 1e6, 2500.0, 1e-9);
  EXPECT_NEAR(sc.end_time / units::ms, 4.0 / 2500.0 * 1e3, 1e-12);  // 1.6 ms
  // one of shear_stress / plate_velocity, and a strain needs moving plates
  EXPECT_THROW(flow::build_scene(config::Config::load(flow::schema(), kQuickScene,
                                                      {"cells.layout=none", "channel.plate_velocity=0.01"}),
                                 false, p, log),
               config::ConfigError);
  EXPECT_THROW(flow::build_scene(config::Config::load(flow::schema(), kQuickScene,
                                                      {"cells.layout=none", "channel.shear_stress=0"}),
                                 false, p, log),
               config::ConfigError);
}

// A shear channel has no outlet: a run that ends (here after a few steps) reports the cell as
// in the channel, not as "not passed by T_max" (the capillary's outcome), in cell_events.csv too.
TEST(ShearChannel, OutcomeSaysTheChannelHasNoOutlet) {
  std::ostringstream log;
  const std::string dir = tmpdir("outcome");
  const auto cfg = config::Config::load(flow::schema(), kQuickScene,
                                        {"cells.membrane_file=" + membrane_file(), "run.output_dir=" + dir,
                                         "run.max_steps=5", "run.vtk=false"});
  flow::Runner r(cfg, log);
  ASSERT_EQ(r.run(), flow::RunStatus::finished) << r.message();
  EXPECT_EQ(r.monitor()->outcome(false), "running");
  EXPECT_EQ(r.monitor()->outcome(true), "in the shear channel (no outlet)");
  std::ifstream events(fs::path(dir) / "cell_events.csv");
  const std::string text((std::istreambuf_iterator<char>(events)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("leading cell: in the shear channel (no outlet)"), std::string::npos) << text;
}

// SCENARIOS.md S1 at the quick preset: after the same strain (shear rate x time = 3), the cell
// at the higher of two shear stresses is more deformed (larger DI = extent along the flow over
// extent along the velocity gradient) than at the lower. The margin is taken from the paper
// preset (dp 0.4 um, 954 nodes) run of the same scene and strain (README, "S1"): there
// DI(5 Pa) = 2.905 and DI(10 Pa) = 2.971, a gap of 0.066; the quick preset must show at least
// half of it (it gave 0.085 when the margin was set).
TEST(ShearFlow, S1QuickHigherStressDeformsMore) {
  constexpr double kPaperGap = 2.971 - 2.905;
  constexpr double kMargin = 0.5 * kPaperGap;
  omp_set_num_threads(2);
  struct Result { double DI, area, volume, strain; long wrong_side; };
  auto run = [&](double tau) {
    std::ostringstream log;
    char t[32];
    std::snprintf(t, sizeof t, "%g", tau);
    const auto cfg = config::Config::load(
        flow::schema(), kQuickScene,
        {"channel.shear_stress=" + std::string(t), "cells.membrane_file=" + membrane_file(), "run.vtk=false",
         "run.checkpoint_interval=0", "run.progress_interval=60", "run.output_dir=" + tmpdir(std::string("tau") + t)});
    flow::Runner r(cfg, log);
    EXPECT_EQ(r.run(), flow::RunStatus::finished) << r.message();
    const auto& row = r.cell_rows().back();
    return Result{row.DI, row.area_ratio, row.volume_rest_ratio, r.scene().shear_rate() * r.solver().time, row.wrong_side};
  };
  const Result lo = run(5.0), hi = run(10.0);
  std::printf("S1 quick, strain %.3f: DI(5 Pa) %.4f, DI(10 Pa) %.4f, gap %.4f (margin %.4f); A/A0 %.4f / %.4f, "
              "V/V_rest %.4f / %.4f\n", hi.strain, lo.DI, hi.DI, hi.DI - lo.DI, kMargin, lo.area, hi.area, lo.volume, hi.volume);
  // the run stops at the first step that reaches the end: within one step (shear rate x dt
  // = 5.5e-5 at 5 Pa, 1.1e-4 at 10 Pa)
  EXPECT_NEAR(lo.strain, 3.0, 2e-4);
  EXPECT_NEAR(hi.strain, 3.0, 2e-4);
  EXPECT_GT(hi.DI - lo.DI, kMargin);
  for (const Result& r : {lo, hi}) {
    EXPECT_EQ(r.wrong_side, 0);
    EXPECT_LT(std::abs(r.area - 1.0), 0.01);
    EXPECT_LT(std::abs(r.volume - 1.0), 0.01);  // issue #9 (before: 0.961 at 10 Pa)
  }
}
