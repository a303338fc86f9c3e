#pragma once
// The optimizer benchmark across problems (`quadtune bench-optimizers --suite`): several
// single-problem benchmarks (tuner/benchmark/optimizer_benchmark.hpp), one per (problem, budget), read
// together.
//
// Gap: per problem, f* is the best cost any run found at any budget, and a run's gap is its
// best minus f* [W]: 0 for the best run, the same unit as L.
// Targets: per problem f* + tol |f*|, tol = 1e-1, 1e-2, 1e-3, 1e-4; the ECDF of an algorithm
// at a budget is the fraction of (run, problem, target) triples reached within e evaluations
// (COCO's runtime distribution, Hansen et al. 2021, over the problems of that budget).
// Equal wall time: per (problem, budget), T is the smallest median wall time of a whole run
// over the algorithms (the fastest method's time for the budget); an algorithm's gap at equal
// time is that of its best cost after T seconds, read off each run's timestamps.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tuner/benchmark/optimizer_benchmark.hpp"

namespace quadtune {

/// One block of the plan: these problems at this budget with this many seeds.
struct SuiteBlock {
  std::vector<std::string> problems;
  long budget = 0;
  int seeds = 0;
};

/// The plan ("paper"): every tuning problem at 300 and 1500 evaluations with 5
/// seeds, and PC and SC on both tasks at 6000 with 3 seeds.
[[nodiscard]] std::vector<SuiteBlock> paper_suite_plan();

/// The algorithms of the suite: auto, csa, cmaes, then NLopt's GN_DIRECT_L, GN_CRS2_LM,
/// GN_MLSL_LDS, LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD (GN_ISRES and GN_ESCH, last on
/// the single-problem benchmark, bench/results/optimizers-pc-p2p, are left out to save hours).
[[nodiscard]] std::vector<std::string> suite_algorithms();

struct GapSummary {
  double median = 0.0, q25 = 0.0, q75 = 0.0;  ///< over the seeds [W]
};

struct SuiteResult {
  std::vector<OptimizerBenchmarkResult> blocks;  ///< one per (problem, budget), plan order
  std::vector<std::string> algorithms;
  std::vector<long> budgets;                     ///< increasing
  std::map<std::string, double> f_star;          ///< per problem: best of any run at any budget

  /// Gap of the runs of `algorithm` on (problem, budget); nullopt when that block was not run.
  [[nodiscard]] std::optional<GapSummary> gap(const std::string& problem, long budget,
                                              const std::string& algorithm) const;
  /// The same at equal wall time (the module comment); nullopt when not run.
  [[nodiscard]] std::optional<GapSummary> gap_at_equal_time(const std::string& problem, long budget,
                                                            const std::string& algorithm) const;
  /// T of (problem, budget) [s].
  [[nodiscard]] std::optional<double> equal_time(const std::string& problem, long budget) const;
  /// Median over the problems run at `budget` of the per-problem median gaps.
  [[nodiscard]] double median_gap(long budget, const std::string& algorithm, bool equal_time = false) const;
  /// The problems run at `budget`, plan order.
  [[nodiscard]] std::vector<std::string> problems_at(long budget) const;
  /// ECDF at `budget` over (run, problem, target), as in OptimizerBenchmarkResult::ecdf.
  [[nodiscard]] std::vector<EcdfPoint> ecdf(long budget, const std::string& algorithm) const;

  [[nodiscard]] const OptimizerBenchmarkResult* block(const std::string& problem, long budget) const;
};

/// Reads the per-block results into one (f*, budgets); the blocks must share the algorithms.
[[nodiscard]] SuiteResult combine_suite(std::vector<OptimizerBenchmarkResult> blocks);

}  // namespace quadtune
