// Simulations per second, scalar path against the lane path (docs/model.md#simulations-in-
// lanes), side by side in one process: eight runs of p2p-T (25 s, BS3, h = 1 ms) at the paper's
// gains with eight noise seeds, one at a time (simulate) or as one batch (simulate_lanes).
// Counter sims_per_s: simulations per second of wall time on one thread.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench/bench_common.hpp"
#include "core/controllers/any_controller.hpp"
#include "core/gain_set.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/simulation.hpp"

namespace quadtune::bench {
namespace {

struct Eight {
  SimSetup setup;
  std::vector<AnyController> controllers;
  std::vector<PlantSample> samples;
  std::vector<LaneRun> runs;
};

Eight eight(ControllerKind kind, PlantCase plant) {
  Scenario s = p2p_t_nominal();
  s.plant = plant;
  Eight e;
  e.setup = s.setup();
  const ControllerContext ctx{e.setup.nominal, e.setup.controller};
  for (int i = 0; i < kLaneWidth; ++i) {
    e.controllers.push_back(make_controller(paper_gains(kind), ctx));
    PlantSample smp = s.sample();
    smp.noise_seed = 1 + static_cast<std::uint64_t>(i);
    e.samples.push_back(smp);
  }
  for (int i = 0; i < kLaneWidth; ++i) e.runs.push_back({&e.controllers[i], &e.samples[i]});
  return e;
}

void BM_Scalar(benchmark::State& state, ControllerKind kind, PlantCase plant) {
  const Eight e = eight(kind, plant);
  for (auto _ : state)
    for (int i = 0; i < kLaneWidth; ++i)
      benchmark::DoNotOptimize(simulate(e.setup, e.samples[i], e.controllers[i]).objective);
  state.counters["sims_per_s"] =
      benchmark::Counter(kLaneWidth, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Lanes(benchmark::State& state, ControllerKind kind, PlantCase plant) {
  const Eight e = eight(kind, plant);
  std::vector<RunSummary> out(kLaneWidth);
  for (auto _ : state) {
    simulate_lanes(e.setup, e.runs, out);
    benchmark::DoNotOptimize(out[0].objective);
  }
  state.counters["sims_per_s"] =
      benchmark::Counter(kLaneWidth, benchmark::Counter::kIsIterationInvariantRate);
}

#define QT_LANES_PAIR(K, P, NAME)                                                  \
  BENCHMARK_CAPTURE(BM_Scalar, NAME, ControllerKind::K, PlantCase::P)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Lanes, NAME, ControllerKind::K, PlantCase::P)->Unit(benchmark::kMillisecond)

QT_LANES_PAIR(PC, Nominal, PC_nominal);
QT_LANES_PAIR(WC, Nominal, WC_nominal);
QT_LANES_PAIR(MC, Nominal, MC_nominal);
QT_LANES_PAIR(SC, Nominal, SC_nominal);
QT_LANES_PAIR(PC, Perturbed, PC_perturbed);
QT_LANES_PAIR(SC, Perturbed, SC_perturbed);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
