// One full closed-loop run per controller: p2p-T, 25 s, BS3 h = 1 ms (25,000 steps, three
// right-hand sides each, the controller at every stage), paper gains, no SampleSink — what
// one candidate of a tuning run costs. Counters:
//   ns_per_step  wall time / steps
//   sims_per_s   simulations per second of wall time
//   x_real_time  simulated seconds per wall second
#include <benchmark/benchmark.h>

#include "bench/bench_common.hpp"
#include "core/gain_set.hpp"
#include "core/simulation.hpp"

namespace quadtune::bench {
namespace {

void BM_Simulate(benchmark::State& state, ControllerKind kind, PlantCase plant) {
  Scenario s = p2p_t_nominal();
  s.plant = plant;
  const GainSet gains = paper_gains(kind);
  RunSummary r;
  for (auto _ : state) {
    r = simulate(s, gains);
    benchmark::DoNotOptimize(r.objective);
  }
  if (r.diverged) state.SkipWithError("the benchmark run diverged");
  const auto rate = benchmark::Counter::kIsIterationInvariantRate;
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(r.steps) * 1e-9,
                         rate | benchmark::Counter::kInvert);
  state.counters["sims_per_s"] = benchmark::Counter(1.0, rate);
  state.counters["x_real_time"] = benchmark::Counter(r.t_end, rate);
}

/// PC at paper gains with one gain replaced: a candidate that diverges (tests/
/// early_divergence_test.cpp checks the same runs' step counts).
void BM_SimulateDiverging(benchmark::State& state, const char* gain, double value) {
  const Scenario s = p2p_t_nominal();
  GainSet gains = paper_gains(ControllerKind::PC);
  for (std::size_t i = 0; i < gains.names.size(); ++i)
    if (gains.names[i] == gain) gains.values[static_cast<Eigen::Index>(i)] = value;
  RunSummary r;
  for (auto _ : state) {
    r = simulate(s, gains);
    benchmark::DoNotOptimize(r.objective);
  }
  if (!r.diverged) state.SkipWithError("the candidate did not diverge");
  state.counters["t_div_s"] = r.t_end;
  state.counters["steps"] = static_cast<double>(r.steps);
  state.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(r.steps) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_Simulate, PC_p2pT_nominal, ControllerKind::PC, PlantCase::Nominal)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, WC_p2pT_nominal, ControllerKind::WC, PlantCase::Nominal)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, MC_p2pT_nominal, ControllerKind::MC, PlantCase::Nominal)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, SC_p2pT_nominal, ControllerKind::SC, PlantCase::Nominal)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simulate, PC_p2pT_perturbed, ControllerKind::PC, PlantCase::Perturbed)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_SimulateDiverging, PC_ki_x_1000, "ki_x", 1000.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulateDiverging, PC_k_phi_100, "k_phi", 100.0)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
