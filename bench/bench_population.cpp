// Population evaluation: 30 candidates of the PC p2p-T job (one nominal scenario, paper
// profile, log bounds x/÷10 around the paper gains) through TuningObjective on 1 and 2
// threads. Candidates lie near the centre of the cube (factors within about ±12 % of the
// paper gains), so every run completes its 25 s and the load is even; parallel efficiency
// = time(1 thread) / (2 x time(2 threads)), reported in bench/results/README.md.
#include <benchmark/benchmark.h>

#include <vector>

#include <Eigen/Core>

#include "bench/bench_common.hpp"
#include "bench/bench_jobs.hpp"
#include "core/simd/lane_batch.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace quadtune::bench {
namespace {

JobSpec population_job() {
  return pc_p2p_t_job().name("bench-population").algorithm("csa").max_evaluations(30).spec("bench_population.toml");
}


/// One population of n candidates per iteration on `threads` threads.
void evaluate_population(benchmark::State& state, int n, int threads) {
  static const JobSpec job = population_job();
  TuningObjective objective(job, threads);
  const std::vector<Eigen::VectorXd> points = bench::centre_candidates(n, job.space.dim());
  std::vector<double> costs;
  for (auto _ : state) {
    objective.evaluate(points, costs);
    benchmark::DoNotOptimize(costs.data());
  }
  if (objective.diverged() > 0) state.SkipWithError("a benchmark candidate diverged");
  state.counters["sims_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Population30(benchmark::State& state) {
  evaluate_population(state, 30, static_cast<int>(state.range(0)));
}

// Wall time, not the main thread's CPU time: the work runs on TBB's workers.
BENCHMARK(BM_Population30)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

/// 64 candidates (a CMA-ES or cuckoo generation of a robust job is that size or more) on
/// range(0) threads, one run at a time (range(1) = 0) or in lanes (1): parallel efficiency
/// with lanes = time(1 thread) / (2 x time(2 threads)) of the lane rows.
void BM_Population64(benchmark::State& state) {
  set_lane_target(state.range(1) ? LaneTarget::Auto : LaneTarget::Off);
  evaluate_population(state, 64, static_cast<int>(state.range(0)));
  set_lane_target(LaneTarget::Auto);
}
BENCHMARK(BM_Population64)
    ->Args({1, 0})->Args({2, 0})->Args({1, 1})->Args({2, 1})
    ->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
