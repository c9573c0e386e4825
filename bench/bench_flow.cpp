// Flow benchmark (issues #3, #4): the S2 capillary (d_c = 6.8 um) at dp = 0.4 um,
//  - plasma only, with 1 and 2 threads (default precision, mixed), and with 2 threads in double;
//  - coupled: the five S2 cells (954-node membranes made here as shapegen makes them), 2 threads;
// each for a fixed number of steps, the median of 3 runs. Prints particle counts,
// particle-steps per second (fluid + membrane + cytoplasm particles x steps / wall second; wall
// particles reported separately and not counted), wall seconds per simulated microsecond, the
// share of time in the membrane forces and the surface contact, the coupled / plasma-only ratio, and peak memory.
// Then the plasma case in a developed flow (after 0.05 ms of flow), to compare with the seeded
// lattice's figure, and plasma-only cost scaling at dp 0.5 / 0.4 / 0.33 um (one run each).
// Then the coupled case at a previous default against the current one, interleaved (A, B, A, B,
// A, B; one run each), with their time steps, the medians and the ratio of wall seconds per
// simulated microsecond: the viscous number 0.125 (issue #12) and the node-based membrane
// contact (issue #9) against the current defaults, and the cytoplasm's viscosity explicit (the
// default) against sub-steps (sph.viscosity_substeps).
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "rbc/measures.hpp"
#include "rbc/membrane_file.hpp"
#include "rest_shape.hpp"
#include "runner.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {

std::string make_membrane(int nodes, const fs::path& dir) {
  const MembraneFileData d = shapegen::default_rest_shape(nodes);
  const std::string p = (dir / ("rbc" + std::to_string(nodes) + ".h5")).string();
  write_membrane_file(p, d);
  return p;
}

struct Result {
  size_t moving = 0, wall = 0;
  double rate = 0, s_per_us = 0, membrane_share = 0, dt = 0;
  double rebuilds = 0;       // list builds within the timed steps (median)
  double rebuild_share = 0;  // their share of the timed wall time (median)
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// warm_us > 0: the flow is first advanced, untimed, to that simulated time (a developed flow:
// particles off the seeded lattice, moving, the lists rebuilt every few tens of steps).
Result measure(const config::Config& cfg, int threads, int steps, int reps = 3, double warm_us = 0) {
  std::vector<double> rates, spu, share, builds, build_share;
  Result out;
  for (int rep = 0; rep < reps; ++rep) {
    std::ostringstream log;
    flow::Runner r(cfg, log);
    omp_set_num_threads(threads);  // gmsh resets it during the set-up
    auto& s = r.solver();
    double t_mem = 0;
    if (r.scene().cells) {
      // the membrane forces and the surface contact, timed
      s.external_forces = [&t_mem, forces = s.external_forces](sph::ParticleSet& p) {
        const auto t0 = std::chrono::steady_clock::now();
        forces(p);
        t_mem += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      };
    }
    while (s.time < warm_us) s.step();
    t_mem = 0;
    const double sim0 = s.time;
    const long builds0 = s.rebuilds;
    const double build_s0 = s.rebuild_seconds;
    const auto t1 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) s.step();
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    builds.push_back(double(s.rebuilds - builds0));
    build_share.push_back((s.rebuild_seconds - build_s0) / w);
    out.moving = out.wall = 0;
    for (size_t i = 0; i < r.particles().size(); ++i) (r.particles().is_wall(i) ? out.wall : out.moving)++;
    rates.push_back(out.moving * double(steps) / w / 1e6);
    spu.push_back(w / (s.time - sim0));
    share.push_back(t_mem / w);
    out.dt = s.next_dt();
  }
  out.rate = median(rates);
  out.s_per_us = median(spu);
  out.membrane_share = median(share);
  out.rebuilds = median(builds);
  out.rebuild_share = median(build_share);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 300;
  const double dp = argc > 2 ? std::atof(argv[2]) : 0.4;
  const int nodes = argc > 3 ? std::atoi(argv[3]) : 954;
  const auto dir = fs::temp_directory_path() / "rbc_bench_flow";
  fs::create_directories(dir);
  // the plasma-only settings at spacing d
  const auto settings = [&](double d) {
    return std::vector<std::string>{"sph.dp=" + std::to_string(d), "run.vtk=false", "run.checkpoint_interval=0",
                                    "run.output_interval=1000", "run.output_dir=" + dir.string()};
  };
  const std::vector<std::string> base = settings(dp);
  auto plasma = config::Config::load(flow::schema(), "", base);
  auto coupled_over = base;
  coupled_over.insert(coupled_over.end(), {"cells.layout=train", "cells.count=5", "cells.l1=3.4", "cells.spacing=4.0",
                                           "cells.membrane_file=" + make_membrane(nodes, dir)});
  auto coupled = config::Config::load(flow::schema(), "", coupled_over);
  std::printf("# S2 capillary (d_c 6.8 um), dp = %.2f um, %d steps per run, median of 3\n", dp, steps);
  std::printf("%-10s %8s %10s %8s %18s %10s %15s %9s\n", "case", "threads", "moving", "wall", "Mparticle-steps/s",
              "s_per_us", "membrane_share", "rebuilds");
  Result ref;
  for (int threads : {1, 2}) {
    if (threads > omp_get_num_procs()) break;
    const Result r = measure(plasma, threads, steps);
    std::printf("%-10s %8d %10zu %8zu %18.3f %10.3f %15s %9.0f\n", "plasma", threads, r.moving, r.wall, r.rate,
                r.s_per_us, "-", r.rebuilds);
    ref = r;
  }
  const int threads = std::min(2, omp_get_num_procs());
  {
    auto over = base;
    over.push_back("sph.precision=double");
    const Result d = measure(config::Config::load(flow::schema(), "", over), threads, steps);
    std::printf("%-10s %8d %10zu %8zu %18.3f %10.3f %15s %9.0f\n", "plasma-dbl", threads, d.moving, d.wall, d.rate,
                d.s_per_us, "-", d.rebuilds);
    std::printf("mixed (default) / double precision particle-steps per second (%d threads): %.3f\n", threads,
                ref.rate / d.rate);
  }
  const Result c = measure(coupled, threads, steps);
  std::printf("%-10s %8d %10zu %8zu %18.3f %10.3f %14.1f%% %9.0f\n", "coupled", threads, c.moving, c.wall, c.rate,
              c.s_per_us, 100 * c.membrane_share, c.rebuilds);
  std::printf("coupled / plasma-only particle-steps per second (%d threads): %.3f\n", threads, c.rate / ref.rate);
  // The figure users get: the same plasma case after 0.05 ms of flow (untimed), when the
  // particles have left the lattice and the lists are rebuilt every few tens of steps; the
  // seeded lattice at rest needs few or no rebuilds in its first steps.
  {
    const double warm_us = 50;
    const Result dv = measure(plasma, threads, steps, 1, warm_us);  // one run: the warm-up is ~4000 steps
    std::printf("%-10s %8d %10zu %8zu %18.3f %10.3f %15s %9.0f\n", "plasma-dev", threads, dv.moving, dv.wall, dv.rate,
                dv.s_per_us, "-", dv.rebuilds);
    std::printf("developed (after %.0f us) / seeded-lattice plasma particle-steps per second (%d threads): %.3f; list "
                "builds in %d steps %.0f / %.0f, their share of the wall time %.1f %% / %.1f %% (one developed run)\n",
                warm_us, threads, dv.rate / ref.rate, steps, dv.rebuilds, ref.rebuilds, 100 * dv.rebuild_share,
                100 * ref.rebuild_share);
  }
  // Cost scaling with the problem size: plasma only at dp 0.5, 0.4 and 0.33 um (about 2x the
  // particles each), from the seeded lattice; the cost per particle-step should stay flat.
  {
    std::vector<std::pair<double, Result>> rows;
    for (double d : {0.5, 0.4, 0.33}) {
      rows.emplace_back(d, measure(config::Config::load(flow::schema(), "", settings(d)), threads, steps, 1));
    }
    for (const auto& [d, r] : rows)
      std::printf("scaling: dp %.2f um, %zu moving / %zu wall particles, %.3f M particle-steps/s, %.1f ns per "
                  "particle-step (%d threads, one run)\n",
                  d, r.moving, r.wall, r.rate, 1e3 / r.rate, threads);
    std::printf("scaling: cost per particle-step at dp 0.33 / dp 0.5: %.3f\n", rows[0].second.rate / rows[2].second.rate);
  }
  // A setting (A) against another (B; default: the current defaults), coupled, interleaved A, B,
  // A, B, A, B (one run each): time steps, s per simulated us, the medians and their ratio.
  const auto interleaved = [&](const std::string& override_a, const std::string& what,
                                const std::string& override_b = "") {
    auto over = coupled_over;
    over.push_back(override_a);
    const auto cfg_a = config::Config::load(flow::schema(), "", over);
    auto over_b = coupled_over;
    if (!override_b.empty()) over_b.push_back(override_b);
    const auto cfg_b = config::Config::load(flow::schema(), "", over_b);
    std::vector<double> a, b, ra_rate, rb_rate;
    double dt_a = 0, dt_b = 0;
    for (int rep = 0; rep < 3; ++rep) {
      const Result ra = measure(cfg_a, threads, steps, 1), rb = measure(cfg_b, threads, steps, 1);
      a.push_back(ra.s_per_us);
      b.push_back(rb.s_per_us);
      ra_rate.push_back(ra.rate);
      rb_rate.push_back(rb.rate);
      dt_a = ra.dt;
      dt_b = rb.dt;
      std::printf("coupled, %s, pair %d: %.3f / %.3f s per simulated us, %.3f / %.3f M particle-steps/s\n",
                  what.c_str(), rep + 1, ra.s_per_us, rb.s_per_us, ra.rate, rb.rate);
    }
    std::vector<double> pair_ratio;  // each pair's B / A: robust to the machine's drift between pairs
    for (size_t k = 0; k < a.size(); ++k) pair_ratio.push_back(b[k] / a[k]);
    std::printf("coupled, %s: dt %.4e / %.4e us; medians %.3f / %.3f s per simulated us, %.3f / %.3f M "
                "particle-steps/s; ratio of s per simulated us (B / A) %.3f, median of the pairs' ratios %.3f\n",
                what.c_str(), dt_a, dt_b, median(a), median(b), median(ra_rate), median(rb_rate),
                median(b) / median(a), median(pair_ratio));
  };
  // the viscous number: the previous default (Morris's 0.125) against the current one
  char visc[64];
  std::snprintf(visc, sizeof visc, "viscous number 0.125 / %.3g", coupled.real("sph.viscous_number"));
  interleaved("sph.viscous_number=0.125", visc);
  // the membrane contact: node-based in the pair loop (the earlier rule) against the surface's
  interleaved("cells.contact_model=nodes", "contact nodes / " + coupled.string("cells.contact_model"));
  // the cytoplasm's excess viscosity explicit (the default) against sub-steps (sph.viscosity_substeps;
  // the automatic sound speed then follows MODEL.md's rule: README, Time step)
  interleaved("sph.viscosity_substeps=false", "cytoplasm viscosity explicit / sub-steps", "sph.viscosity_substeps=true");
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak memory (max RSS): %.1f MiB\n", ru.ru_maxrss / 1024.0);
  return 0;
}
