// Time per px4 run, scalar path against the lane path (core/px4/px4_loop.hpp,
// docs/model.md#simulations-in-lanes), side by side in one process: eight px4-step runs (10 s,
// h = 500 us) of the Gazebo x500 with PX4's x500 parameters, each run with its own mass, wind,
// delay and rate gains, one at a time (simulate_px4) or as one batch (simulate_px4_lanes) at
// each instruction set, forced through Highway's own switch (hwy::SetSupportedTargetsForTest:
// the process then sees a machine with that target as its best). A target this machine lacks
// is skipped. Counters: s_per_run, wall time per run on one thread; sims_per_s, its inverse.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <hwy/targets.h>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/parameters.hpp"
#include "core/px4/px4_run.hpp"
#include "core/simd/lane_batch.hpp"

namespace quadtune::bench {
namespace {

using namespace quadtune::px4;

struct Eight {
  std::vector<Airframe> airframes;
  std::vector<CascadeSettings> settings;
  std::vector<Px4LaneRun> runs;
  RunOptions options;
};

Eight eight(Task task) {
  Eight e;
  const CascadeSettings x500 = cascade_settings(x500_params());
  e.options.task = task;
  for (int i = 0; i < kPx4LaneWidth; ++i) {
    Airframe a;
    a.mass *= 1.0 + 0.02 * i;
    e.airframes.push_back(a);
    CascadeSettings s = x500;
    s.rate.p = s.rate.p * (1.f + 0.05f * static_cast<float>(i));
    e.settings.push_back(s);
  }
  for (int i = 0; i < kPx4LaneWidth; ++i) {
    Px4LaneRun run{&e.airframes[static_cast<std::size_t>(i)], &e.settings[static_cast<std::size_t>(i)]};
    run.wind_ned = Eigen::Vector3d(0.25 * i, -0.1 * i, 0.0);
    run.delay = 0.0005 * (i % 3);
    e.runs.push_back(run);
  }
  return e;
}

void counters(benchmark::State& state) {
  state.counters["sims_per_s"] = benchmark::Counter(kPx4LaneWidth, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["s_per_run"] = benchmark::Counter(
      kPx4LaneWidth, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Px4Scalar(benchmark::State& state, Task task) {
  const Eight e = eight(task);
  for (auto _ : state)
    for (const Px4LaneRun& run : e.runs) {
      RunOptions o = e.options;
      o.wind_ned = run.wind_ned;
      o.delay = run.delay;
      benchmark::DoNotOptimize(simulate_px4(*run.airframe, *run.settings, o).L);
    }
  counters(state);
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

void BM_Px4Lanes(benchmark::State& state, Task task, LaneTarget target) {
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
  const Eight e = eight(task);
  for (auto _ : state) benchmark::DoNotOptimize(simulate_px4_lanes(e.runs, e.options)[0].L);
  counters(state);
  hwy::SetSupportedTargetsForTest(0);
  set_lane_target(LaneTarget::Auto);
}

#define QT_PX4_CASE(TASK, NAME)                                                                          \
  BENCHMARK_CAPTURE(BM_Px4Scalar, NAME, Task::TASK)->Unit(benchmark::kMillisecond);                       \
  BENCHMARK_CAPTURE(BM_Px4Lanes, NAME##_avx512, Task::TASK, LaneTarget::Avx512)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_Px4Lanes, NAME##_avx2, Task::TASK, LaneTarget::Avx2)->Unit(benchmark::kMillisecond);     \
  BENCHMARK_CAPTURE(BM_Px4Lanes, NAME##_sse4, Task::TASK, LaneTarget::Sse4)->Unit(benchmark::kMillisecond);     \
  BENCHMARK_CAPTURE(BM_Px4Lanes, NAME##_baseline, Task::TASK, LaneTarget::Baseline)->Unit(benchmark::kMillisecond)

QT_PX4_CASE(step, px4_step);
QT_PX4_CASE(helix, px4_helix);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
