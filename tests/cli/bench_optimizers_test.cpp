// The optimizer benchmark: the library's statistics on hand-made runs, determinism per seed,
// and `quadtune bench-optimizers` end to end on a test function and, tiny, on pc-p2p.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tuner/benchmark/optimizer_benchmark.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/benchmark/optimizer_suite.hpp"
#include "tuner/benchmark/test_functions.hpp"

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
            "problem = banana: expected one of pc-p2p, wc-p2p, mc-p2p, sc-p2p, pc-helix, wc-helix, mc-helix, "
            "sc-helix, robust-pc-p2p, sphere, rosenbrock, ackley, rastrigin, griewank, ellipsoid");
}

TEST(OptimizerBenchmarkOptions, RejectsABudgetBelowOneCuckooPopulation) {
  OptimizerBenchmarkOptions o;
  o.algorithms = {"csa"};
  o.budget = 10;
  EXPECT_EQ(o.validate().value(),
            "algorithms: csa: budget.max_evaluations = 10: below one population of 15 nests");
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

TEST(OptimizerBenchmark, TheDeterministicAlgorithmsGiveTheSameRunAtEverySeed) {
  // The benchmark runs them once and copies the run to every seed: that is only fair if the
  // seed does not matter. Rastrigin from an off-centre start: plenty of room to differ.
  TestFunction f = make_test_function("rastrigin", 4);
  f.shift = Eigen::VectorXd::Constant(4, 1.1);
  const BatchObjective obj = [&](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) {
    for (std::size_t i = 0; i < p.size(); ++i) c[i] = f(p[i]);
  };
  StopCriteria s;
  s.max_evaluations = 300;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 0.3);
  for (const std::string& a : deterministic_algorithms()) {
    OptimizerOptions one, two;
    one.seed = 1;
    two.seed = 987654321;
    const OptimizerResult r1 = make_optimizer(a, one)->minimize(obj, 4, x0, s, {});
    const OptimizerResult r2 = make_optimizer(a, two)->minimize(obj, 4, x0, s, {});
    EXPECT_EQ(r1.best_unit, r2.best_unit) << a;
    EXPECT_EQ(r1.evaluations, r2.evaluations) << a;
    ASSERT_EQ(r1.history.size(), r2.history.size()) << a;
    for (std::size_t i = 0; i < r1.history.size(); ++i) EXPECT_EQ(r1.history[i].median, r2.history[i].median) << a;
  }
  // And the stochastic ones do depend on it (so the test can tell).
  for (const char* a : {"GN_CRS2_LM", "LN_PRAXIS", "cmaes"}) {
    OptimizerOptions one, two;
    one.seed = 1;
    two.seed = 2;
    const OptimizerResult r1 = make_optimizer(a, one)->minimize(obj, 4, x0, s, {});
    const OptimizerResult r2 = make_optimizer(a, two)->minimize(obj, 4, x0, s, {});
    std::vector<double> m1, m2;
    for (const BatchRecord& b : r1.history) m1.push_back(b.median);
    for (const BatchRecord& b : r2.history) m2.push_back(b.median);
    EXPECT_NE(m1, m2) << a;
  }
}

TEST(OptimizerBenchmark, ADeterministicAlgorithmRunsOnceAndStandsForEverySeed) {
  OptimizerBenchmarkOptions o;
  o.problem = "sphere";
  o.dim = 3;
  o.budget = 80;
  o.seeds = 3;
  o.algorithms = {"LN_COBYLA"};
  int calls = 0;
  o.on_run = [&](const BenchmarkRun&) { ++calls; };
  const OptimizerBenchmarkResult r = run_optimizer_benchmark(o);
  EXPECT_EQ(calls, 1);
  ASSERT_EQ(r.runs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r.runs[k].seed, k + 1);
    EXPECT_EQ(r.runs[k].best, r.runs[0].best);
  }
}

TEST(OptimizerBenchmark, TheCacheAnswersAFinishedRunAndOnlyThatRun) {
  const fs::path dir = fresh_dir("cache");
  OptimizerBenchmarkOptions o;
  o.problem = "rastrigin";
  o.dim = 3;
  o.budget = 90;
  o.seeds = 2;
  o.algorithms = {"csa", "GN_CRS2_LM"};
  o.cache_dir = dir.string();
  const OptimizerBenchmarkResult first = run_optimizer_benchmark(o);
  for (const BenchmarkRun& r : first.runs) EXPECT_FALSE(r.from_cache);
  EXPECT_TRUE(fs::exists(dir / "csa-s2.json"));

  // A corrupted file (as if cut short) and a deleted one are run again; the rest read back.
  testing::write_file(dir / "csa-s1.json", "{\"key\": ");
  fs::remove(dir / "GN_CRS2_LM-s2.json");
  const OptimizerBenchmarkResult second = run_optimizer_benchmark(o);
  ASSERT_EQ(second.runs.size(), 4u);
  EXPECT_FALSE(second.runs[0].from_cache);
  EXPECT_TRUE(second.runs[1].from_cache);
  EXPECT_TRUE(second.runs[2].from_cache);
  EXPECT_FALSE(second.runs[3].from_cache);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(second.runs[k].best, first.runs[k].best) << k;
    EXPECT_EQ(second.runs[k].evaluations, first.runs[k].evaluations) << k;
    ASSERT_EQ(second.runs[k].trace.size(), first.runs[k].trace.size());
    for (std::size_t i = 0; i < first.runs[k].trace.size(); ++i)
      EXPECT_EQ(second.runs[k].trace[i].best, first.runs[k].trace[i].best);
  }
  // Another budget is another run: nothing read back.
  o.budget = 120;
  for (const BenchmarkRun& r : run_optimizer_benchmark(o).runs) EXPECT_FALSE(r.from_cache);
  fs::remove_all(dir);
}

// The committed suite's runs (bench/results/optimizers-suite/runs) must answer a clone made
// anywhere: a run's key names the gains folder's file by that folder, not by where it lies.
TEST(OptimizerBenchmark, ACachedTuningRunIsReadBackFromACopyOfTheGainsFolderElsewhere) {
  const fs::path dir = fresh_dir("cache-moved");
  for (const char* where : {"a", "b"}) {
    fs::create_directories(dir / where / "untuned");
    testing::write_file(dir / where / "untuned" / "pc.json", read_file(testing::source_path("data/gains/untuned/pc.json")));
  }
  OptimizerBenchmarkOptions o;
  o.problem = "pc-p2p";
  o.budget = 3;
  o.seeds = 1;
  o.algorithms = {"LN_COBYLA"};
  o.cache_dir = (dir / "runs").string();
  o.gains_dir = (dir / "a" / "untuned").string();
  const OptimizerBenchmarkResult first = run_optimizer_benchmark(o);
  ASSERT_EQ(first.runs.size(), 1u);
  EXPECT_FALSE(first.runs[0].from_cache);
  EXPECT_NE(first.problem_description.find("g0 = untuned/pc.json;"), std::string::npos) << first.problem_description;
  o.gains_dir = (dir / "b" / "untuned/").string();
  const OptimizerBenchmarkResult second = run_optimizer_benchmark(o);
  EXPECT_TRUE(second.runs[0].from_cache);
  EXPECT_EQ(second.runs[0].best, first.runs[0].best);
  // Gains given by path are named as given: another file is another run.
  o.base_gains = (dir / "b" / "untuned" / "pc.json").string();
  EXPECT_FALSE(run_optimizer_benchmark(o).runs[0].from_cache);
  fs::remove_all(dir);
}

BenchmarkRun timed_run(const std::string& algorithm, std::uint64_t seed, std::vector<TracePoint> trace, double wall) {
  BenchmarkRun r;
  r.algorithm = algorithm;
  r.seed = seed;
  r.trace = std::move(trace);
  r.best = r.trace.back().best;
  r.wall_s = wall;
  return r;
}

OptimizerBenchmarkResult block(const std::string& problem, long budget, std::vector<BenchmarkRun> runs) {
  OptimizerBenchmarkResult b;
  b.options.problem = problem;
  b.options.budget = budget;
  b.options.seeds = 2;
  b.options.algorithms = {"a", "b"};
  b.runs = std::move(runs);
  b.f_best = INFINITY;
  for (const auto& r : b.runs) b.f_best = std::min(b.f_best, r.best);
  for (const char* name : {"a", "b"}) {
    AlgorithmSummary s;
    s.algorithm = name;
    std::vector<double> walls;
    for (const auto& r : b.runs)
      if (r.algorithm == name) walls.push_back(r.wall_s);
    s.median_wall_s = quantile(walls, 0.5);
    b.summaries.push_back(s);
  }
  return b;
}

TEST(OptimizerSuite, GapsAreToTheBestOfAnyBudgetAndEqualTimeReadsTheTimestamps) {
  // Problem p: the best of any run is 10 (b at budget 200). a is slow, b fast.
  std::vector<OptimizerBenchmarkResult> blocks;
  blocks.push_back(block("p", 100, {timed_run("a", 1, {{1, 14.0, 0.5}, {80, 12.0, 4.0}}, 4.0),
                                    timed_run("a", 2, {{1, 14.0, 0.5}, {90, 11.0, 4.5}}, 5.0),
                                    timed_run("b", 1, {{1, 14.0, 0.1}, {50, 13.0, 1.0}}, 2.0),
                                    timed_run("b", 2, {{1, 14.0, 0.1}, {60, 12.0, 1.5}}, 2.0)}));
  blocks.push_back(block("p", 200, {timed_run("a", 1, {{1, 14.0, 1.0}}, 8.0), timed_run("a", 2, {{1, 14.0, 1.0}}, 8.0),
                                    timed_run("b", 1, {{150, 10.0, 3.0}}, 4.0),
                                    timed_run("b", 2, {{150, 11.0, 3.0}}, 4.0)}));
  const SuiteResult s = combine_suite(std::move(blocks));
  EXPECT_EQ(s.budgets, (std::vector<long>{100, 200}));
  EXPECT_EQ(s.f_star.at("p"), 10.0);
  const auto ga = s.gap("p", 100, "a");
  ASSERT_TRUE(ga);
  EXPECT_DOUBLE_EQ(ga->median, 1.5);  // gaps 2 and 1
  EXPECT_DOUBLE_EQ(s.median_gap(100, "b"), 2.5);  // gaps 3 and 2
  // Equal time at budget 100: T = b's median wall time, 2 s; a had only reached 14 by then.
  EXPECT_DOUBLE_EQ(*s.equal_time("p", 100), 2.0);
  EXPECT_DOUBLE_EQ(s.gap_at_equal_time("p", 100, "a")->median, 4.0);
  EXPECT_DOUBLE_EQ(s.gap_at_equal_time("p", 100, "b")->median, 2.5);
  EXPECT_FALSE(s.gap("q", 100, "a"));
  // ECDF at 200: targets 10 (1 + tol) for tol 10 % .. 0.01 %: b's seed 1 reaches all four
  // at 150 evaluations, seed 2 (11) the 10 % one only; a nothing. 5 of 8 triples.
  const auto e = s.ecdf(200, "b");
  ASSERT_FALSE(e.empty());
  EXPECT_DOUBLE_EQ(e.back().fraction, 5.0 / 8.0);
  EXPECT_EQ(e.back().evaluations, 200);
  EXPECT_DOUBLE_EQ(s.ecdf(200, "a").back().fraction, 0.0);
}

TEST(BenchOptimizersCli, ASuiteWritesItsTablesAndResumesFromTheRunsItKept) {
  const fs::path dir = fresh_dir("suite");
  const std::string args = "--problems pc-p2p,sc-p2p --budgets 16,30 --seeds 2 --algorithms auto,LN_BOBYQA --out " +
                           dir.string();
  const testing::CommandResult r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = read_file(dir / "suite.md");
  EXPECT_NE(md.find("# Optimizer benchmark across the paper's problems"), std::string::npos);
  EXPECT_NE(md.find("auto's median gap over the problems"), std::string::npos) << md;
  EXPECT_NE(md.find("## 30 evaluations: gap per problem"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "ecdf-b16.svg"));
  EXPECT_TRUE(fs::exists(dir / "ecdf-b30.svg"));
  EXPECT_TRUE(fs::exists(dir / "sc-p2p-b30" / "optimizers.md"));
  // 2 problems x 2 budgets x (auto: 2 seeds, BOBYQA: run once, copied) = 16 rows.
  const std::string csv = read_file(dir / "suite.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 17);
  EXPECT_NE(r.err.find("sc-p2p at 30: auto seed 2"), std::string::npos) << r.err;

  const testing::CommandResult again = run_cli(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read_file(dir / "suite.csv").substr(0, 200), csv.substr(0, 200));
  EXPECT_NE(again.err.find("(read back)"), std::string::npos);
  EXPECT_EQ(again.err.find(" s\n"), std::string::npos) << "a run ran again: " << again.err;
  fs::remove_all(dir);
}

TEST(BenchOptimizersCli, ASuiteRefusesAnUnknownProblemBeforeRunningAnything) {
  const fs::path dir = fresh_dir("suite-bad");
  const testing::CommandResult r = run_cli("--problems pc-p2p,xx-p2p --budgets 16 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--problems: xx-p2p: expected one of pc-p2p, wc-p2p"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir));
  const testing::CommandResult b = run_cli("--problems pc-p2p --budgets 16,x --out " + dir.string());
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("--budgets: x: expected a positive whole number"), std::string::npos) << b.err;
}

TEST(BenchOptimizersCli, ABadBudgetIsAUsageErrorWithExitCode2) {
  const testing::CommandResult r = run_cli("--problem sphere --budget 0 --out " + fresh_dir("bad").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("quadtune: error: --budget = 0: must be at least 1"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace quadtune
