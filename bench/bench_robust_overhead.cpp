// Robust tuning's overhead (issue target: at most 1.1x the sum of its simulations run one by
// one): a PC p2p-T job on an uncertainty set of 16 draws, 4 candidates per batch, through
// TuningObjective (candidate set-up, the backend, the aggregate) on one thread, against the
// same 64 simulations called directly with controllers built once. Both on one thread, side
// by side in one run: the ratio of the two times is the overhead.
#include <benchmark/benchmark.h>

#include <vector>

#include <Eigen/Core>

#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace quadtune::bench {
namespace {

constexpr const char* kJob = R"(
name = "bench-robust"
[controller]
kind = "pc"
base_gains = "paper"
[task]
kind = "p2p"
traj = "T"
profile = "paper"
[[scenarios]]
plant = "perturbed"
[uncertainty]
samples = 16
seed = 3
m = { dist = "uniform", rel = 0.2 }
Ixx = { dist = "uniform", rel = 0.2 }
Iyy = { dist = "uniform", rel = 0.2 }
wind_x = { dist = "uniform", range = [-1, 1] }
[objective]
aggregate = "cvar"
cvar_level = 0.75
[budget]
max_evaluations = 100
)";

const JobSpec& job() {
  static const JobSpec j = parse_job_text(kJob, "bench_robust.toml", ".");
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
