// Membrane benchmark: energy+force evaluations per second of the 954-node membrane (both
// bending forms) and the wall time of the full default rest-shape run.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>

#include "rbc/measures.hpp"
#include "rbc/membrane.hpp"
#include "rest_shape.hpp"

using namespace rbc;

namespace {

struct Fixture {
  SurfaceMesh s = make_sphere_mesh(954, 3.1);
  TopologyPtr topo = std::make_shared<const Topology>(s.topo);
  MembraneReference ref = MembraneReference::from_sphere(*topo, s.x, 0.6);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_MembraneForces(benchmark::State& state) {
  const auto& fx = fixture();
  auto mod = MembraneModuli::defaults();
  mod.bending = state.range(0) ? BendingForm::helfrich : BendingForm::published;
  const Membrane m(fx.topo, fx.ref, mod);
  Points x = fx.s.x;
  x.row(2) *= 0.6;
  Points f(3, x.cols());
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.forces(x, f));
    benchmark::ClobberMemory();
  }
  state.counters["evals_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(to_string(mod.bending) + ", 954 nodes");
}
BENCHMARK(BM_MembraneForces)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_RestShapeDefault(benchmark::State& state) {
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    // the whole shapegen job: mesh, reference, minimisation, shape analysis
    const auto s = make_sphere_mesh(954, 3.1);
    auto topo = std::make_shared<const Topology>(s.topo);
    const Membrane m(topo, MembraneReference::from_sphere(*topo, s.x, 0.6), MembraneModuli::defaults());
    shapegen::MinimizerOptions opt;
    opt.progress_every = 0;
    const auto r = shapegen::minimize_rest_shape(m, shapegen::initial_shape(s.x, "oblate", 0.6), opt, nullptr);
    const auto shape = analyse_disc(*topo, r.x);
    benchmark::DoNotOptimize(shape.diameter);
    state.counters["evaluations"] = r.evaluations;
    state.counters["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetLabel(shape.is_biconcave() ? "biconcave" : "NOT biconcave");
  }
}
BENCHMARK(BM_RestShapeDefault)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(false);

}  // namespace

BENCHMARK_MAIN();
