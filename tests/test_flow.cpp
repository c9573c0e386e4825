// flowsolver through its scene / runner path: gmsh -> CGAL -> seeding -> SPH.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "rbc/units.hpp"
#include <omp.h>

#include "rbc/membrane_terms.hpp"
#include "runner.hpp"
#include "isolated_call.hpp"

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

// A wall surface written as ASCII STL (a user's surface file, full precision) into a fresh
// temporary folder `name`; returns the file's path.
std::string ascii_stl(const flow::WallSurface& surf, const std::string& name) {
  const std::string dir = tmpdir(name);
  fs::create_directories(dir);
  const std::string path = dir + "/surface.stl";
  std::ofstream f(path);
  f.precision(17);
  f << "solid surface\n";
  for (const auto& t : surf.triangles) {
    f << "facet normal 0 0 0\nouter loop\n";
    for (int v : t) f << "vertex " << surf.x(0, v) << ' ' << surf.x(1, v) << ' ' << surf.x(2, v) << '\n';
    f << "endloop\nendfacet\n";
  }
  f << "endsolid surface\n";
  return path;
}

void run_until(flow::SphSolver& s, double t_end_us) {
  while (s.time + 1e-12 < t_end_us) s.step();
}

}  // namespace

// Hagen-Poiseuille in a straight periodic tube of radius 5 um built by gmsh, queried by CGAL.
// In both pair-loop precisions (sph.precision).
class HagenPoiseuille : public ::testing::TestWithParam<std::string> {};

TEST_P(HagenPoiseuille, FlowRateInGmshTube) {
  const double a = 5.0, L = 4.8, dp = 0.4;
  const double dP_Pa = 1000.0 * L / 57.2;  // the S2 pressure gradient
  std::ostringstream log;
  flow::Runner r(scene({"capillary.length=" + std::to_string(L), "capillary.constriction_diameter=10.0",
                        "capillary.constriction_x=2.4", "sph.dp=" + std::to_string(dp),
                        "drive.inlet_pressure=" + std::to_string(dP_Pa), "run.output_dir=" + tmpdir("hp_" + GetParam()),
                        "run.vtk=false", "sph.precision=" + GetParam()}),
                 log);
  auto& s = r.solver();
  const double mu = s.params().species[0].mu, nu = mu / s.params().species[0].rho0;
  run_until(s, 1.2 * a * a / nu);
  const double G = dP_Pa * units::Pa / L;
  const double Q_exact = std::numbers::pi * std::pow(a, 4) * G / (8 * mu);
  const double Q = r.flow_rate_mean();
  std::printf("Hagen-Poiseuille (%s) a = %.1f um, dp = %.2f: Q = %.5f um^3/us, exact %.5f, error %.2f%% (%ld steps)\n%s",
              GetParam().c_str(), a, dp, Q, Q_exact, 100 * (Q / Q_exact - 1), s.steps, log.str().c_str());
  EXPECT_LT(std::abs(Q / Q_exact - 1), 0.05);
  EXPECT_EQ(r.escaped_count(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Precision, HagenPoiseuille, ::testing::Values("mixed", "double"),
                         [](const auto& info) { return info.param; });

// N steps, checkpoint, resume, N more == 2N uninterrupted, bit for bit, on one thread; in both
// pair-loop precisions.
class Checkpoint : public ::testing::TestWithParam<std::string> {};

TEST_P(Checkpoint, ResumeIsBitForBit) {
  omp_set_num_threads(1);
  const std::vector<std::string> base = {"geometry.type=channel", "channel.length=6", "channel.height=5",
                                         "channel.width=5", "channel.plate_velocity=0.01", "sph.dp=0.5",
                                         "drive.inlet_pressure=2.0", "run.vtk=false", "run.checkpoint_interval=0",
                                         "run.end_time=1.0", "sph.precision=" + GetParam()};
  auto with = [&](std::vector<std::string> extra) {
    auto v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  const int N = 60;
  std::ostringstream log;
  const std::string da = tmpdir("ck_a_" + GetParam()), db = tmpdir("ck_b_" + GetParam());
  flow::Runner a(scene(with({"run.output_dir=" + da, "run.max_steps=" + std::to_string(2 * N)})), log);
  ASSERT_EQ(a.run(), flow::RunStatus::finished);
  flow::Runner b(scene(with({"run.output_dir=" + db, "run.max_steps=" + std::to_string(N)})), log);
  ASSERT_EQ(b.run(), flow::RunStatus::finished);  // writes db/checkpoint.h5 at the end
  auto cp = flow::Runner::resume(db + "/checkpoint.h5", {}, log);
  flow::Runner& c = *cp;
  ASSERT_EQ(c.run(), flow::RunStatus::finished);
  EXPECT_EQ(c.solver().steps, 2 * N);
  EXPECT_EQ(a.solver().time, c.solver().time);
  auto& pa = a.particles();
  auto& pc = c.particles();
  ASSERT_EQ(pa.size(), pc.size());
  size_t differing = 0;
  pa.for_each_field([&](const char* name, auto& va) {
    pc.for_each_field([&](const char* nc, auto& vc) {
      if (std::string(name) != nc) return;
      if constexpr (std::is_same_v<decltype(va), decltype(vc)>) {
        for (size_t i = 0; i < va.size(); ++i) differing += !(va[i] == vc[i]);
      }
    });
  });
  EXPECT_EQ(differing, 0u);
  omp_set_num_threads(omp_get_num_procs());
}

INSTANTIATE_TEST_SUITE_P(Precision, Checkpoint, ::testing::Values("mixed", "double"),
                         [](const auto& info) { return info.param; });

// A run resumed with a shorter run.output_interval (--resume --set, e.g. to look at the last
// steps before an instability in detail) writes its outputs on the new grid from the resume on,
// not from the next output time the checkpoint stored for the old interval.
TEST(CheckpointResume, ShorterOutputIntervalTakesEffectAtOnce) {
  omp_set_num_threads(1);
  std::ostringstream log;
  const std::string d = tmpdir("ck_interval");
  flow::Runner b(scene({"geometry.type=channel", "channel.length=6", "channel.height=5", "channel.width=5",
                        "channel.plate_velocity=0.01", "sph.dp=0.5", "drive.inlet_pressure=2.0", "run.vtk=true",
                        "run.checkpoint_interval=0", "run.end_time=1.0", "run.output_interval=1.0", "run.max_steps=40",
                        "run.output_dir=" + d}),
                 log);
  ASSERT_EQ(b.run(), flow::RunStatus::finished);
  const double t_b = b.solver().time;                 // us; the next output would be at 1 ms
  const double step_ms = t_b / 40 / 1000.0;
  const std::string every = std::to_string(5 * step_ms);  // an output every 5 steps
  auto cp = flow::Runner::resume(d + "/checkpoint.h5",
                                 {"run.output_interval=" + every, "run.max_steps=60", "run.output_dir=" + d}, log);
  const size_t samples = cp->series().time.size();
  ASSERT_EQ(cp->run(), flow::RunStatus::finished);
  size_t vtu = 0;
  for (const auto& e : std::filesystem::directory_iterator(d))
    vtu += e.path().extension() == ".vtu" && e.path().filename().string().rfind("particles_", 0) == 0;
  // 20 steps at one output per 5 steps: 4 outputs (+ 1 at the end), and samples at a tenth of that
  EXPECT_GE(vtu, 1u + 4u);  // the one at t = 0, then the resumed run's
  EXPECT_GE(cp->series().time.size(), samples + 15u);
  omp_set_num_threads(omp_get_num_procs());
}

namespace {
double total_mass(const sph::ParticleSet& p) {
  double m = 0;
  for (size_t i = 0; i < p.size(); ++i)
    if (!p.is_wall(i)) m += p.m[i];
  return m;
}
double mean_speed(const sph::ParticleSet& p) {
  double s = 0;
  size_t n = 0;
  for (size_t i = 0; i < p.size(); ++i)
    if (!p.is_wall(i)) {
      s += std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
      ++n;
    }
  return s / n;
}
}  // namespace

// The S2 stenosed capillary at the quick preset: driven at 1000 Pa it flows, stays inside its
// walls and keeps its mass; not driven, it stays at rest.
TEST(StenosedCapillary, QuiescentStaysAtRestDrivenFlows) {
  std::ostringstream log;
  const std::vector<std::string> common = {"sph.dp=0.5", "run.vtk=false", "run.end_time=0.02", "run.checkpoint_interval=0"};
  auto cfg = [&](std::string p, std::string dir, std::vector<std::string> extra = {}) {
    auto v = common;
    v.push_back("drive.inlet_pressure=" + p);
    v.push_back("run.output_dir=" + tmpdir(dir));
    v.insert(v.end(), extra.begin(), extra.end());
    return scene(v);
  };
  flow::Runner driven(cfg("1000", "driven"), log);
  const size_t n0 = driven.particles().size();
  const double m0 = total_mass(driven.particles());
  ASSERT_EQ(driven.run(), flow::RunStatus::finished) << driven.message();
  const double u_driven = mean_speed(driven.particles());
  EXPECT_EQ(driven.particles().size(), n0);
  EXPECT_EQ(driven.escaped_count(), 0u);
  EXPECT_NEAR(total_mass(driven.particles()), m0, 1e-12 * m0);
  EXPECT_GT(driven.flow_rate_mean(), 0.0);

  // Same sound speed as the driven case, and a background pressure as large as the drive, so
  // that any imbalance of the wall treatment at the curved gmsh wall would set the fluid moving.
  std::ostringstream c;
  c.precision(17);
  c << driven.solver().params().c;
  flow::Runner still(cfg("0", "quiescent", {"sph.sound_speed=" + c.str(), "sph.background_pressure=1000"}), log);
  ASSERT_EQ(still.run(), flow::RunStatus::finished) << still.message();
  const double v_max = still.solver().stats().max_speed;
  std::printf("stenosed capillary (dp 0.5): driven mean speed %.4e m/s; quiescent max speed %.4e m/s = %.3f%%\n",
              u_driven, v_max, 100 * v_max / u_driven);
  EXPECT_LE(v_max, 0.005 * u_driven);
}

// A run stopped as unstable says where its largest density error is and what the lowest fluid
// pressure is, and names the background pressure when that pressure is negative (the S6 runs
// through narrow necks went unstable so). Made unstable on purpose: a driven tube with a density
// error threshold of 2e-4, hit within the first steps of the start-up.
TEST(UnstableRun, MessageNamesTheLowestPressureAndTheBackgroundPressure) {
  const double L = 4.8;
  for (const double p_b : {0.0, 1000.0}) {
    std::ostringstream log;
    flow::Runner r(scene({"capillary.length=" + std::to_string(L), "capillary.constriction_diameter=10.0",
                          "capillary.constriction_x=2.4", "sph.dp=0.5", "drive.inlet_pressure=" + std::to_string(1000.0 * L / 57.2),
                          "sph.background_pressure=" + std::to_string(p_b), "sph.max_density_error=2e-4",
                          "run.end_time=0.02", "run.output_dir=" + tmpdir("unstable"), "run.vtk=false"}),
                   log);
    ASSERT_EQ(r.run(), flow::RunStatus::unstable) << r.message();
    const std::string msg = r.message();
    // the state the run stopped on: its lowest fluid pressure and its largest density error
    const auto& p = r.particles();
    double p_low = 1e300, err = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p.is_wall(i)) continue;
      p_low = std::min(p_low, p.p[i] / units::Pa);
      err = std::max(err, std::abs(p.rho[i] / r.solver().params().species[p.species[i]].rho0 - 1.0));
    }
    std::printf("p_b %.0f Pa: %s\n", p_b, msg.c_str());
    const auto at = msg.find("lowest fluid pressure ");
    ASSERT_NE(at, std::string::npos) << msg;
    EXPECT_NEAR(std::stod(msg.substr(at + 22)), p_low, 0.5) << msg;
    const auto e_at = msg.find("largest density error ");
    ASSERT_NE(e_at, std::string::npos) << msg;
    EXPECT_NEAR(std::stod(msg.substr(e_at + 22)), err, 1e-3 * err) << msg;
    if (p_b == 0.0) {
      EXPECT_LT(p_low, 0.0);  // the start-up rarefies somewhere
      EXPECT_NE(msg.find("sph.background_pressure above"), std::string::npos) << msg;
    } else {
      EXPECT_GT(p_low, 0.0);
      EXPECT_EQ(msg.find("negative"), std::string::npos) << msg;
    }
  }
}

// gmsh is initialised once per process (each initialize/finalize pair leaks inside gmsh 4.8) and
// every use starts from a cleared model: a capillary built after other gmsh work (another
// profile at another mesh size, a user's surface file, a file gmsh cannot read) is the same
// mesh to the last bit, and a surface file read after a failed one is read whole.
TEST(UserSurface, GmshUsesDoNotLeakIntoEachOther) {
  const flow::CapillaryProfile prof({20.0, 10.0, 10.0, 6.8, 3.2, 0.0, 10.0});
  const auto first = flow::build_capillary_surface(prof, 0.5);
  const flow::CapillaryProfile other({16.0, 8.0, 8.0, 5.0, 4.0, 1.0, 8.0});
  const auto between = flow::build_capillary_surface(other, 0.8);
  (void)flow::load_surface(ascii_stl(between, "between"), true);
  // a file gmsh's reader throws on leaves nothing behind either
  const std::string garbage = tmpdir("garbage_msh") + ".msh";
  {
    std::ofstream f(garbage);
    f << "$MeshFormat\nnot a mesh\n";
  }
  EXPECT_THROW((void)flow::load_surface(garbage, false), std::runtime_error);
  const std::string stl = ascii_stl(first, "after_garbage");
  const auto reread = flow::load_surface(stl, true);
  EXPECT_EQ(reread.triangles.size(), first.triangles.size());
  const auto again = flow::build_capillary_surface(prof, 0.5);
  ASSERT_EQ(first.x.cols(), again.x.cols());
  EXPECT_TRUE((first.x.array() == again.x.array()).all());
  EXPECT_EQ(first.triangles, again.triangles);
  EXPECT_EQ(first.cap, again.cap);
  EXPECT_NE(first.x.cols(), between.x.cols());
}

// A library call in a child process: its answer comes back whole, its exception as an error
// with the same text, its crash as an error with the signal's name; the parent goes on.
TEST(IsolatedCall, AnswersErrorsAndCrashes) {
  std::string big(300000, 'x');  // more than a pipe holds
  big[12345] = '\0';
  EXPECT_EQ(flow::call_isolated("copy", [&big] { return big; }), big);
  try {
    (void)flow::call_isolated("throw", []() -> std::string { throw std::runtime_error("f.msh: unreadable"); });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "f.msh: unreadable");
  }
  try {
    (void)flow::call_isolated("f.msh: the reader", []() -> std::string {
      std::raise(SIGSEGV);
      return "unreachable";
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "f.msh: the reader crashed (SIGSEGV, signal 11)");
  }
  EXPECT_EQ(flow::call_isolated("after", [] { return std::string("still here"); }), "still here");
}

// A user's closed surface (here: the gmsh capillary written as ASCII STL) seeds like the
// built-in capillary.
TEST(UserSurface, StlSeedsLikeTheBuiltInCapillary) {
  const flow::CapillaryProfile prof({20.0, 10.0, 10.0, 6.8, 3.2, 0.0, 10.0});
  const auto surf = flow::build_capillary_surface(prof, 0.5);
  const std::string stl = ascii_stl(surf, "stl");
  const auto loaded = flow::load_surface(stl, true);
  EXPECT_EQ(loaded.triangles.size(), surf.triangles.size());
  size_t caps = 0, caps_built = 0;
  for (auto c : loaded.cap) caps += c;
  for (auto c : surf.cap) caps_built += c;
  EXPECT_EQ(caps, caps_built);
  const flow::SurfaceQuery qa(surf), qb(loaded);
  const auto a = flow::seed_surface(surf, qa, 0.5, 3, true, 1.025, 1.025);
  const auto b = flow::seed_surface(loaded, qb, 0.5, 3, true, 1.025, 1.025);
  EXPECT_EQ(a.fluid, b.fluid);
  EXPECT_EQ(a.wall, b.wall);
  // fluid fills the tube: volume of the fluid lattice ~ volume inside the surface
  const double Vsurf = enclosed_volume(Topology::from_triangles(static_cast<int>(surf.x.cols()), surf.triangles), surf.x);
  EXPECT_NEAR(a.fluid * std::pow(a.dp, 3) / Vsurf, 1.0, 0.03);
}

// A resume rebuilds the run's box from the surface without seeding (surface_lattice) and
// refuses a checkpoint holding another: for a user surface, periodic along x or closed, the
// rebuilt box is the seeded one and the run resumes.
TEST(UserSurface, ResumeRebuildsTheSeededBox) {
  const flow::CapillaryProfile prof({12.0, 8.0, 8.0, 6.0, 2.0, 0.0, 6.0});
  const auto surf = flow::build_capillary_surface(prof, 0.5);
  const std::string stl = ascii_stl(surf, "stl_resume");
  std::ostringstream log;
  for (bool periodic : {true, false}) {
    SCOPED_TRACE(periodic ? "periodic_x" : "closed");
    const auto loaded = flow::load_surface(stl, periodic);
    const flow::SurfaceQuery q(loaded);
    const auto seeded = flow::seed_surface(loaded, q, 0.5, 3, periodic, 1.025, 1.025);
    const auto lattice = flow::surface_lattice(loaded, 0.5, 3, periodic);
    EXPECT_EQ(lattice.box.lo, seeded.box.lo);
    EXPECT_EQ(lattice.box.hi, seeded.box.hi);
    EXPECT_EQ(lattice.box.periodic, seeded.box.periodic);
    EXPECT_EQ(lattice.dp, seeded.dp);
    const std::string out = tmpdir(std::string("stl_run_") + (periodic ? "p" : "c"));
    flow::Runner a(scene({"geometry.type=surface", "surface.file=" + stl, std::string("surface.periodic_x=") + (periodic ? "true" : "false"),
                          "sph.dp=0.5", "run.max_steps=3", "run.end_time=1", "run.vtk=false", "run.output_dir=" + out}),
                   log);
    ASSERT_EQ(a.run(), flow::RunStatus::finished);
    auto c = flow::Runner::resume(out + "/checkpoint.h5", {"run.max_steps=6"}, log);
    EXPECT_EQ(c->scene().box.lo, a.scene().box.lo);
    EXPECT_EQ(c->scene().box.hi, a.scene().box.hi);
    ASSERT_EQ(c->run(), flow::RunStatus::finished);
    EXPECT_EQ(c->solver().steps, 9);  // 3 before, run.max_steps more after the resume
  }
}

TEST(CapillaryProfile, TransitionGeometryAndErrors) {
  const flow::CapillaryProfile s2({57.2, 10.0, 10.0, 6.8, 3.2, 0.0, 30.0});
  EXPECT_NEAR(s2.transition_in_length(), 4.2332, 1e-4);  // SCENARIOS.md: ~4.23 um
  EXPECT_DOUBLE_EQ(s2.radius(30.0), 3.4);
  EXPECT_DOUBLE_EQ(s2.radius(10.0), 5.0);
  EXPECT_NEAR(s2.radius(30.0 - 0.5 * s2.transition_in_length()), 0.5 * (5.0 + 3.4), 1e-9);  // arcs meet half way down
  // continuity and monotonicity across the transition
  double prev = s2.radius(25.0);
  for (double x = 25.0; x <= 30.0; x += 0.01) {
    EXPECT_LE(s2.radius(x), prev + 1e-12);
    EXPECT_LT(std::abs(s2.radius(x) - prev), 0.02);
    prev = s2.radius(x);
  }
  EXPECT_THROW(flow::CapillaryProfile({57.2, 10.0, 10.0, 6.8, 0.7, 0.0, 30.0}), std::invalid_argument);   // R too small
  EXPECT_THROW(flow::CapillaryProfile({57.2, 10.0, 10.0, 6.0, 3.5, 60.0, 30.0}), std::invalid_argument);  // too long
  EXPECT_THROW(flow::CapillaryProfile({-1.0, 10.0, 10.0, 6.0, 3.5, 0.0, 30.0}), std::invalid_argument);
  EXPECT_THROW(flow::CapillaryProfile({57.2, 10.0, 10.0, 12.0, 3.5, 0.0, 30.0}), std::invalid_argument);
}
