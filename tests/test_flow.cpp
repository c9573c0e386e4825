// flowsolver through its scene / runner path: gmsh -> CGAL -> seeding -> SPH.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "rbc/units.hpp"
#include "runner.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {

std::string tmpdir(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("rbc_flow_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

config::Config scene(std::vector<std::string> over) {
  return config::Config::load(flow::schema(), "", over);
}

void run_until(flow::SphSolver& s, double t_end_us) {
  while (s.time + 1e-12 < t_end_us) s.step();
}

}  // namespace

// Hagen-Poiseuille in a straight periodic tube of radius 5 um built by gmsh, queried by CGAL.
TEST(HagenPoiseuille, FlowRateInGmshTube) {
  const double a = 5.0, L = 4.8, dp = 0.4;
  const double dP_Pa = 1000.0 * L / 57.2;  // the S2 pressure gradient
  std::ostringstream log;
  flow::Runner r(scene({"capillary.length=" + std::to_string(L), "capillary.constriction_diameter=10.0",
                        "capillary.constriction_x=2.4", "sph.dp=" + std::to_string(dp),
                        "drive.inlet_pressure=" + std::to_string(dP_Pa), "run.output_dir=" + tmpdir("hp"),
                        "run.vtk=false"}),
                 log);
  auto& s = r.solver();
  const double mu = s.params().species[0].mu, nu = mu / s.params().species[0].rho0;
  run_until(s, 1.2 * a * a / nu);
  const double G = dP_Pa * units::Pa / L;
  const double Q_exact = std::numbers::pi * std::pow(a, 4) * G / (8 * mu);
  const double Q = r.flow_rate_mean();
  std::printf("Hagen-Poiseuille a = %.1f um, dp = %.2f: Q = %.5f um^3/us, exact %.5f, error %.2f%% (%ld steps)\n%s",
              a, dp, Q, Q_exact, 100 * (Q / Q_exact - 1), s.steps, log.str().c_str());
  EXPECT_LT(std::abs(Q / Q_exact - 1), 0.05);
  EXPECT_EQ(r.escaped_count(), 0u);
}
