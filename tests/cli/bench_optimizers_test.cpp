// The optimizer benchmark: the library's statistics on hand-made runs, determinism per seed,
// and `quadtune bench-optimizers` end to end on a test function and, tiny, on pc-p2p.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tuner/optimizer_benchmark.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::read_file;

/// `quadtune bench-optimizers ARGS`, stdout and stderr apart.
testing::CommandResult run_cli(const std::string& args) {
  return testing::run_quadtune("bench-optimizers " + args);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("quadtune_bench_optimizers_" + name);
  fs::remove_all(d);
  return d;
}

BenchmarkRun run_with_trace(std::vector<TracePoint> trace) {
  BenchmarkRun r;
  r.algorithm = "x";
  r.trace = std::move(trace);
  return r;
}

TEST(OptimizerBenchmarkOptions, DefaultsAreValid) {
  EXPECT_EQ(OptimizerBenchmarkOptions{}.validate(), std::nullopt);
}

TEST(OptimizerBenchmarkOptions, RejectsAnUnknownProblemNamingTheChoices) {
  OptimizerBenchmarkOptions o;
  o.problem = "banana";
  EXPECT_EQ(o.validate().value(),
            "problem = banana: expected pc-p2p or one of sphere, rosenbrock, ackley, rastrigin, griewank, ellipsoid");
}

TEST(OptimizerBenchmarkOptions, RejectsABudgetBelowOneCuckooPopulation) {
  OptimizerBenchmarkOptions o;
  o.algorithms = {"csa"};
  o.budget = 10;
  EXPECT_EQ(o.validate().value(),
            "budget = 10: cuckoo search needs at least one population (15 nests)");
}

TEST(OptimizerBenchmark, EvaluationsToReachAreThoseOfTheFirstImprovementAtOrBelowTheTarget) {
  const BenchmarkRun r = run_with_trace({{1, 10.0}, {4, 3.0}, {9, 0.5}});
  EXPECT_EQ(evaluations_to_reach(r, 20.0), 1);
  EXPECT_EQ(evaluations_to_reach(r, 3.0), 4);
  EXPECT_EQ(evaluations_to_reach(r, 1.0), 9);
  EXPECT_EQ(evaluations_to_reach(r, 0.1), std::nullopt);
}

TEST(OptimizerBenchmark, QuantilesInterpolateBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile({7.0}, 0.75), 7.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(OptimizerBenchmark, EcdfCountsRunTargetPairsReachedWithinEachBudget) {
  OptimizerBenchmarkResult res;
  res.options.budget = 20;
  res.targets = {5.0, 1.0};
  res.runs = {run_with_trace({{1, 10.0}, {4, 3.0}, {9, 0.5}}), run_with_trace({{2, 4.0}})};
  const std::vector<EcdfPoint> e = res.ecdf("x");
  // Pairs: run 1 reaches 5 at 4 and 1 at 9; run 2 reaches 5 at 2 and never 1: 3 of 4.
  ASSERT_EQ(e.size(), 5u);
  EXPECT_EQ(e[0].evaluations, 1);
  EXPECT_DOUBLE_EQ(e[0].fraction, 0.0);
  EXPECT_EQ(e[1].evaluations, 2);
  EXPECT_DOUBLE_EQ(e[1].fraction, 0.25);
  EXPECT_EQ(e[2].evaluations, 4);
  EXPECT_DOUBLE_EQ(e[2].fraction, 0.5);
  EXPECT_EQ(e[3].evaluations, 9);
  EXPECT_DOUBLE_EQ(e[3].fraction, 0.75);
  EXPECT_EQ(e[4].evaluations, 20);
  EXPECT_DOUBLE_EQ(e[4].fraction, 0.75);
}

TEST(OptimizerBenchmark, ResultsAreAFunctionOfTheSeedsNotOfTheThreadCount) {
  OptimizerBenchmarkOptions o;
  o.problem = "rastrigin";
  o.dim = 3;
  o.budget = 120;
  o.seeds = 3;
  o.algorithms = {"csa", "GN_CRS2_LM", "GN_ISRES"};
  o.threads = 1;
  const OptimizerBenchmarkResult a = run_optimizer_benchmark(o);
  o.threads = 2;
  const OptimizerBenchmarkResult b = run_optimizer_benchmark(o);
  ASSERT_EQ(a.runs.size(), 9u);
  ASSERT_EQ(b.runs.size(), 9u);
  for (std::size_t k = 0; k < a.runs.size(); ++k) {
    EXPECT_EQ(a.runs[k].algorithm, b.runs[k].algorithm);
    EXPECT_EQ(a.runs[k].seed, b.runs[k].seed);
    EXPECT_EQ(a.runs[k].best, b.runs[k].best);
    EXPECT_EQ(a.runs[k].evaluations, b.runs[k].evaluations);
    ASSERT_EQ(a.runs[k].trace.size(), b.runs[k].trace.size());
    for (std::size_t i = 0; i < a.runs[k].trace.size(); ++i) {
      EXPECT_EQ(a.runs[k].trace[i].evaluations, b.runs[k].trace[i].evaluations);
      EXPECT_EQ(a.runs[k].trace[i].best, b.runs[k].trace[i].best);
    }
  }
  // Different seeds give different cuckoo runs.
  EXPECT_NE(a.runs[0].best, a.runs[1].best);
}

TEST(OptimizerBenchmark, NoRunExceedsTheBudget) {
  OptimizerBenchmarkOptions o;
  o.problem = "sphere";
  o.dim = 2;
  o.budget = 50;
  o.seeds = 1;
  const OptimizerBenchmarkResult r = run_optimizer_benchmark(o);
  EXPECT_EQ(r.runs.size(), default_benchmark_algorithms().size());
  for (const BenchmarkRun& run : r.runs) {
    EXPECT_LE(run.evaluations, 50) << run.algorithm;
    EXPECT_GE(run.evaluations, 1) << run.algorithm;
  }
}

TEST(BenchOptimizersCli, WritesATableAnEcdfPlotAndJsonThatParse) {
  const fs::path dir = fresh_dir("sphere");
  const testing::CommandResult r = run_cli("--problem sphere --dim 3 --budget 60 --seeds 2 --threads 2 "
                           "--algorithms csa,gn_direct_l,LN_SBPLX --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string md = read_file(dir / "optimizers.md");
  EXPECT_NE(md.find("# Optimizer benchmark: sphere"), std::string::npos);
  EXPECT_NE(md.find("| algorithm "), std::string::npos);
  for (const char* a : {"| csa ", "| GN_DIRECT_L ", "| LN_SBPLX "})
    EXPECT_NE(md.find(a), std::string::npos) << a;

  const std::string svg = read_file(dir / "ecdf.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("evaluations"), std::string::npos);

  const auto j = nlohmann::json::parse(read_file(dir / "optimizers.json"));
  EXPECT_EQ(j.at("problem"), "sphere");
  EXPECT_EQ(j.at("budget"), 60);
  EXPECT_EQ(j.at("summaries").size(), 3u);
  EXPECT_EQ(j.at("runs").size(), 6u);
  EXPECT_FALSE(j.at("relative_targets").get<bool>());
  for (const auto& s : j.at("summaries")) {
    EXPECT_EQ(s.at("reached").size(), j.at("targets").size());
    EXPECT_FALSE(s.at("ecdf").empty());
  }
  fs::remove_all(dir);
}

TEST(BenchOptimizersCli, RunsThePcP2pProblemWithTargetsRelativeToTheBestRun) {
  const fs::path dir = fresh_dir("pc");
  const testing::CommandResult r = run_cli("--problem pc-p2p --budget 16 --seeds 1 --algorithms csa,LN_BOBYQA --out " +
                           dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "optimizers.json"));
  EXPECT_EQ(j.at("dim"), 15);
  EXPECT_TRUE(j.at("relative_targets").get<bool>());
  const double f_best = j.at("f_best").get<double>();
  EXPECT_GT(f_best, 0.0);
  EXPECT_LT(f_best, 1e6);  // below the divergence penalty: some candidate completed
  EXPECT_DOUBLE_EQ(j.at("targets").at(1).get<double>(), f_best * 1.01);
  EXPECT_TRUE(fs::exists(dir / "ecdf.svg"));
  fs::remove_all(dir);
}

TEST(BenchOptimizersCli, ABadBudgetIsAUsageErrorWithExitCode2) {
  const testing::CommandResult r = run_cli("--problem sphere --budget 0 --out " + fresh_dir("bad").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("quadtune: error: --budget = 0: must be at least 1"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace quadtune
