// Robust tuning's overhead (issue target: at most 1.1x the sum of its simulations run one by
// one): a PC p2p-T job on an uncertainty set of 16 draws, 4 candidates per batch, through
// TuningObjective (candidate set-up, the backend, the aggregate) on one thread, against the
// same 64 simulations called directly with controllers built once. Both on one thread, side
// by side in one run: the ratio of the two times is the overhead.
#include <benchmark/benchmark.h>

#include <vector>

#include <Eigen/Core>

#include "bench/bench_jobs.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace quadtune::bench {
namespace {

// The perturbed plant crossed with 16 draws of mass, inertia and wind; CVaR of the worst quarter.
const JobSpec& job() {
  static const JobSpec j = pc_p2p_t_job()
                               .name("bench-robust")
                               .scenario("perturbed")
                               .uncertainty(16, 3)
                               .uniform("m", 0.2)
                               .uniform("Ixx", 0.2)
                               .uniform("Iyy", 0.2)
                               .uniform_range("wind_x", -1, 1)
                               .cvar(0.75)
                               .max_evaluations(100)
                               .spec("bench_robust.toml");
  return j;
}

std::vector<Eigen::VectorXd> candidates() {
  std::vector<Eigen::VectorXd> p;
  for (int i = 0; i < 4; ++i) p.push_back(Eigen::VectorXd::Constant(job().space.dim(), 0.48 + 0.01 * i));
  return p;
}

void BM_RobustObjective(benchmark::State& state) {
  TuningObjective objective(job(), 1);
  const auto points = candidates();
  std::vector<double> costs;
  for (auto _ : state) {
    objective.evaluate(points, costs);
    benchmark::DoNotOptimize(costs.data());
  }
  state.counters["sims"] = static_cast<double>(points.size() * objective.cases().size());
}

void BM_SimulationsOneByOne(benchmark::State& state) {
  TuningObjective objective(job(), 1);  // only for its cases and candidates
  const auto points = candidates();
  std::vector<Candidate> cands;
  for (const auto& u : points) cands.push_back(objective.candidate_at(job().space.to_params(u)));
  double sink = 0.0;
  for (auto _ : state) {
    for (const Candidate& c : cands)
      for (const ScenarioCase& sc : objective.cases()) sink += simulate(*sc.setup, sc.sample, *c.controller).objective;
    benchmark::DoNotOptimize(sink);
  }
}

BENCHMARK(BM_RobustObjective)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_SimulationsOneByOne)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace quadtune::bench

BENCHMARK_MAIN();
