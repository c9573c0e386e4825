// Flow benchmark: plasma-only flow in the S2 capillary (d_c = 6.8 um) at dp = 0.4 um for a fixed
// number of steps, with 1 and 2 threads, each the median of 3 runs. Prints particle counts,
// particle-steps per second (fluid particles x steps / wall second; wall particles reported
// separately and not counted), wall seconds per simulated microsecond, and peak memory.
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "runner.hpp"

using namespace rbc;

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 300;
  const double dp = argc > 2 ? std::atof(argv[2]) : 0.4;
  const auto dir = std::filesystem::temp_directory_path() / "rbc_bench_flow";
  std::ostringstream log;
  auto cfg = config::Config::load(flow::schema(), "",
                                  {"sph.dp=" + std::to_string(dp), "run.vtk=false", "run.checkpoint_interval=0",
                                   "run.output_interval=1000", "run.output_dir=" + dir.string()});
  const int max_threads = omp_get_num_procs();
  std::printf("# S2 capillary, plasma only, dp = %.2f um, %d steps per run, median of 3\n", dp, steps);
  std::printf("%8s %12s %12s %16s %14s %14s\n", "threads", "fluid", "wall", "Mparticle-steps/s", "s_per_us", "setup_s");
  for (int threads : {1, 2}) {
    if (threads > max_threads) break;
    omp_set_num_threads(threads);
    std::vector<double> rates, spu, setup;
    size_t fluid = 0, wall = 0;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      flow::Runner r(cfg, log);
      omp_set_num_threads(threads);  // gmsh resets it during the set-up
      auto& s = r.solver();
      const auto t1 = std::chrono::steady_clock::now();
      const double sim0 = s.time;
      for (int k = 0; k < steps; ++k) s.step();
      const auto t2 = std::chrono::steady_clock::now();
      fluid = wall = 0;
      for (size_t i = 0; i < r.particles().size(); ++i) (r.particles().is_wall(i) ? wall : fluid)++;
      const double w = std::chrono::duration<double>(t2 - t1).count();
      rates.push_back(fluid * double(steps) / w / 1e6);
      spu.push_back(w / (s.time - sim0));
      setup.push_back(std::chrono::duration<double>(t1 - t0).count());
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    std::printf("%8d %12zu %12zu %16.3f %14.3f %14.2f\n", threads, fluid, wall, median(rates), median(spu), median(setup));
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak memory (max RSS): %.1f MiB\n", ru.ru_maxrss / 1024.0);
  return 0;
}
