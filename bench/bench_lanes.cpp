// Simulations per second, scalar path against the lane path (docs/model.md#simulations-in-
// lanes), side by side in one process: eight runs of p2p-T (25 s, BS3, h = 1 ms) at the paper's
// gains with eight noise seeds, one at a time (simulate) or as one batch (simulate_lanes) at
// each instruction set, forced through Highway's own switch (hwy::SetSupportedTargetsForTest:
// the process then sees a machine with that target as its best). A target this machine lacks
// is skipped. Counter sims_per_s: simulations per second of wall time on one thread. The
// "effects" cases are the perturbed plant with the rotor lag, a measurement delay and Dryden
// turbulence on, each run with its own time constant, delay, gust intensity and gust seed.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <hwy/targets.h>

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

enum class Plant { Nominal, Perturbed, Effects };

Eight eight(ControllerKind kind, Plant plant) {
  Scenario s = p2p_t_nominal();
  s.plant = plant == Plant::Nominal ? PlantCase::Nominal : PlantCase::Perturbed;
  if (plant == Plant::Effects) {
    s.rotor_time_constant = 0.01;
    s.measurement_delay = 0.001;
    s.turbulence_w20 = 4.0;
  }
  Eight e;
  e.setup = s.setup();
  const ControllerContext ctx{e.setup.nominal, e.setup.controller};
  for (int i = 0; i < kLaneWidth; ++i) {
    e.controllers.push_back(make_controller(paper_gains(kind), ctx));
    PlantSample smp = s.sample();
    smp.noise_seed = 1 + static_cast<std::uint64_t>(i);
    if (plant == Plant::Effects) {
      // Values the paper's gains fly with to the end (WC loses its margin beyond about 1 ms of
      // delay, PC beyond about 50 ms of lag: docs/model.md), so that every lane runs 25 s.
      const bool wc = kind == ControllerKind::WC;  // the most delay-sensitive of the four
      smp.rotor_time_constant = wc ? 0.004 + 0.0005 * i : 0.01 + 0.001 * i;
      smp.measurement_delay = wc ? 0.0 : 0.001 * (i % 2);
      smp.turbulence_w20 = 1.0 + 0.5 * i;
      smp.turbulence_seed = 100 + static_cast<std::uint64_t>(i);
    }
    e.samples.push_back(smp);
  }
  for (int i = 0; i < kLaneWidth; ++i) e.runs.push_back({&e.controllers[i], &e.samples[i]});
  return e;
}

void BM_Scalar(benchmark::State& state, ControllerKind kind, Plant plant) {
  const Eight e = eight(kind, plant);
  for (auto _ : state)
    for (int i = 0; i < kLaneWidth; ++i)
      benchmark::DoNotOptimize(simulate(e.setup, e.samples[i], e.controllers[i]).objective);
  state.counters["sims_per_s"] =
      benchmark::Counter(kLaneWidth, benchmark::Counter::kIsIterationInvariantRate);
}

/// Highway's targets for a machine whose best is `t` (Baseline: none of the x86 ones).
std::int64_t machine_with_best(LaneTarget t) {
  switch (t) {
    case LaneTarget::Avx512: return HWY_AVX3 | HWY_AVX2 | HWY_SSE4 | HWY_SSSE3;
    case LaneTarget::Avx2: return HWY_AVX2 | HWY_SSE4 | HWY_SSSE3;
    case LaneTarget::Sse4: return HWY_SSE4 | HWY_SSSE3;
    default: return HWY_EMU128;
  }
}

void BM_Lanes(benchmark::State& state, ControllerKind kind, Plant plant, LaneTarget target) {
  hwy::SetSupportedTargetsForTest(0);  // the real machine
  if (lane_target_unavailable(target)) {
    state.SkipWithError("this machine lacks the target");
    return;
  }
  hwy::SetSupportedTargetsForTest(machine_with_best(target));
  set_lane_target(LaneTarget::Auto);
  if (lane_target_in_use() != lane_target_name(target)) {
    state.SkipWithError(("Auto chose " + lane_target_in_use()).c_str());
    return;
  }
  const Eight e = eight(kind, plant);
  std::vector<RunSummary> out(kLaneWidth);
  for (auto _ : state) {
    simulate_lanes(e.setup, e.runs, out);
    benchmark::DoNotOptimize(out[0].objective);
  }
  state.counters["sims_per_s"] =
      benchmark::Counter(kLaneWidth, benchmark::Counter::kIsIterationInvariantRate);
  hwy::SetSupportedTargetsForTest(0);
  set_lane_target(LaneTarget::Auto);
}

#define QT_LANES_CASE(K, P, NAME)                                                               \
  BENCHMARK_CAPTURE(BM_Scalar, NAME, ControllerKind::K, Plant::P)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Lanes, NAME##_avx512, ControllerKind::K, Plant::P, LaneTarget::Avx512)     \
      ->Unit(benchmark::kMillisecond);                                                          \
  BENCHMARK_CAPTURE(BM_Lanes, NAME##_avx2, ControllerKind::K, Plant::P, LaneTarget::Avx2)         \
      ->Unit(benchmark::kMillisecond);                                                          \
  BENCHMARK_CAPTURE(BM_Lanes, NAME##_sse4, ControllerKind::K, Plant::P, LaneTarget::Sse4)         \
      ->Unit(benchmark::kMillisecond);                                                          \
  BENCHMARK_CAPTURE(BM_Lanes, NAME##_baseline, ControllerKind::K, Plant::P,                       \
                    LaneTarget::Baseline)                                                       \
      ->Unit(benchmark::kMillisecond)

QT_LANES_CASE(PC, Nominal, PC_nominal);
QT_LANES_CASE(WC, Nominal, WC_nominal);
QT_LANES_CASE(MC, Nominal, MC_nominal);
QT_LANES_CASE(SC, Nominal, SC_nominal);
QT_LANES_CASE(PC, Perturbed, PC_perturbed);
QT_LANES_CASE(WC, Perturbed, WC_perturbed);
QT_LANES_CASE(MC, Perturbed, MC_perturbed);
QT_LANES_CASE(SC, Perturbed, SC_perturbed);
QT_LANES_CASE(PC, Effects, PC_effects);
QT_LANES_CASE(WC, Effects, WC_effects);
QT_LANES_CASE(MC, Effects, MC_effects);
QT_LANES_CASE(SC, Effects, SC_effects);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
