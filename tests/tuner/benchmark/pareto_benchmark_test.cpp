#include "tuner/benchmark/pareto_benchmark.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tuner/pareto/nsga2.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

ParetoRunFile sample_run(const std::string& problem, const std::string& method, long budget, std::uint64_t seed,
                         std::vector<std::vector<double>> front) {
  ParetoRunFile r;
  r.problem = problem;
  r.method = method;
  r.budget = budget;
  r.seed = seed;
  r.population = 40;  // ZDT's at 1,000 evaluations: the benchmark refuses a cell of mixed populations
  r.evaluations = 40 * (budget / 40);
  r.objectives = {"f1", "f2"};
  r.front = std::move(front);
  r.wall_s = 0.25;
  return r;
}

/// Writes `r` where the benchmark keeps it: at the path its problem, budget, method and seed name.
void write_run(const fs::path& dir, const ParetoRunFile& r) {
  write_pareto_run_file(pareto_run_path(dir, r.problem, r.budget, r.method, r.seed), r);
}

TEST(ParetoRunFile, RoundTripsThroughItsFileUnderTheDocumentedName) {
  const TempDir dir("pareto-bench");
  ParetoRunFile r = sample_run("zdt1", "nsga2", 1000, 3, {{0.0, 1.0}, {0.25, 0.5}});
  r.swap_probability = 0.5;
  const fs::path file = pareto_run_path(dir.path(), "zdt1", 1000, "nsga2", 3);
  EXPECT_EQ(file, dir.path() / "runs" / "zdt1-b1000" / "nsga2-seed3.json");
  write_pareto_run_file(file, r);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp")) << "the temporary file is renamed, not left";
  const auto back = read_pareto_run_file(file);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->problem, "zdt1");
  EXPECT_EQ(back->method, "nsga2");
  EXPECT_EQ(back->budget, 1000);
  EXPECT_EQ(back->seed, 3u);
  EXPECT_EQ(back->population, 40);
  EXPECT_EQ(back->swap_probability, 0.5);
  EXPECT_EQ(back->evaluations, 1000);
  EXPECT_EQ(back->objectives, r.objectives);
  EXPECT_EQ(back->front, r.front);
  std::ifstream in(file);
  EXPECT_EQ(nlohmann::json::parse(in)["schema"], "quadtune-pareto-run/1");
}

TEST(ParetoRunFile, AHalfWrittenOrForeignFileDoesNotCount) {
  const TempDir dir("pareto-bench");
  const fs::path file = dir / "cut.json";
  const std::string whole = pareto_run_to_json(sample_run("zdt1", "nsga2", 1000, 1, {{0.0, 1.0}})).dump();
  std::ofstream(file) << whole.substr(0, whole.size() / 2);
  EXPECT_FALSE(read_pareto_run_file(file)) << "a file cut short is not a run";
  std::ofstream(file, std::ios::trunc) << R"({"schema": "quadtune-pareto-run/0"})";
  EXPECT_FALSE(read_pareto_run_file(file));
  EXPECT_FALSE(read_pareto_run_file(dir / "missing.json"));
  nlohmann::json bad = pareto_run_to_json(sample_run("zdt1", "nsga2", 1000, 1, {{0.0, 1.0}}));
  bad["front"] = {{0.0, 1.0, 2.0}};
  EXPECT_THROW((void)pareto_run_from_json(bad), std::runtime_error);
}

TEST(ParetoBenchmark, ReadsFinishedRunsBackAndRerunsOnlyTheMissingOrBrokenOnes) {
  const TempDir dir("pareto-bench");
  ParetoBenchmarkOptions o;
  o.problems = {"zdt1", "dtlz2"};
  o.budgets = {150, 80};  // populations of 8 (a 25th of the budget at most): 18 and 10 generations
  o.seeds = 2;
  o.out = dir.path();
  int ran = 0, read = 0;
  o.on_run = [&](const ParetoRunFile& r) { (r.from_cache ? read : ran) += 1; };
  const std::vector<ParetoRunFile> first = run_pareto_benchmark(o);
  ASSERT_EQ(first.size(), 8u);
  EXPECT_EQ(ran, 8);
  EXPECT_EQ(read, 0);
  EXPECT_EQ(first[0].population, nsga2_default_population(30, 150));
  EXPECT_EQ(first[0].population, 8);
  EXPECT_EQ(first[0].evaluations, 144) << "N floor(budget / N): a generation that would exceed it is not started";
  for (const auto& r : first) EXPECT_FALSE(r.front.empty());

  ran = read = 0;
  const std::vector<ParetoRunFile> again = run_pareto_benchmark(o);
  EXPECT_EQ(ran, 0) << "every run has its file";
  EXPECT_EQ(read, 8);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(again[i].front, first[i].front);

  // One file removed, one cut short (as by a kill without the rename): those two run again, to
  // the same fronts (each run a function of its seed).
  fs::remove(pareto_run_path(dir.path(), "zdt1", 150, "nsga2-hv", 2));
  const fs::path cut = pareto_run_path(dir.path(), "dtlz2", 80, "nsga2-hv", 1);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  ran = read = 0;
  const std::vector<ParetoRunFile> third = run_pareto_benchmark(o);
  EXPECT_EQ(ran, 2);
  EXPECT_EQ(read, 6);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(third[i].front, first[i].front) << i;
}

/// The benchmark of one cell, ZDT1 at 1,000 evaluations, seed 1, in `dir`: where the cache
/// tests leave a stale run.
ParetoBenchmarkOptions zdt1_seed1_at_1000(const fs::path& dir) {
  ParetoBenchmarkOptions o;
  o.problems = {"zdt1"};
  o.budgets = {1000};
  o.seeds = 1;
  o.out = dir;
  return o;
}

/// Leaves `left` in dir's runs, then runs the benchmark of zdt1_seed1_at_1000: the runs it made
/// (not read back).
std::vector<ParetoRunFile> runs_made_after_leaving(const fs::path& dir, const ParetoRunFile& left) {
  write_run(dir, left);
  ParetoBenchmarkOptions o = zdt1_seed1_at_1000(dir);
  std::vector<ParetoRunFile> made;
  o.on_run = [&](const ParetoRunFile& r) { if (!r.from_cache) made.push_back(r); };
  (void)run_pareto_benchmark(o);
  return made;
}

TEST(ParetoBenchmark, RunsAgainARunMadeWithAnotherPopulationAndScoresNoMixedCell) {
  const TempDir dir("pareto-bench");
  // A run left from before the population rule gave ZDT 40 at 1,000 evaluations (it was 72).
  ParetoRunFile stale = sample_run("zdt1", "nsga2-hv", 1000, 1, {{0.0, 1.0}});
  stale.population = 72;
  const std::vector<ParetoRunFile> made = runs_made_after_leaving(dir.path(), stale);
  ASSERT_EQ(made.size(), 1u) << "made again, not read back";
  EXPECT_EQ(made[0].population, 40);
  EXPECT_EQ(read_pareto_run_file(pareto_run_path(dir.path(), "zdt1", 1000, "nsga2-hv", 1))->population, 40);

  // A reference's run of the old population beside it: the scores refuse the cell, naming it.
  ParetoRunFile old_reference = sample_run("zdt1", "pagmo-nsga2", 1000, 1, {{0.0, 2.0}});
  old_reference.population = 72;
  write_run(dir.path(), old_reference);
  try {
    (void)score_pareto_runs(dir.path());
    FAIL() << "a cell of two populations was scored";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "zdt1 at 1000 evaluations: runs with populations 40 (nsga2-hv seed 1) and 72 (pagmo-nsga2 seed 1); "
              "every method must have the same population: delete the stale runs in " +
                  (dir.path() / "runs" / "zdt1-b1000").string() + " and make them again");
  }
}

TEST(ParetoBenchmark, RunsAgainAQuadtuneRunMadeWithAnotherVariation) {
  // A run made with another swap_probability or offspring than the default is made again with
  // the default; a run file from before either key has none, and was made with the default
  // (SBX alone, 0; lambda = its population), so it is read back.
  const TempDir dir("pareto-bench-variation");
  const auto methods_made_after_leaving = [&](const ParetoRunFile& left) {
    std::vector<std::string> methods;
    for (const ParetoRunFile& r : runs_made_after_leaving(dir.path(), left)) methods.push_back(r.method);
    return methods;
  };
  ParetoRunFile other = sample_run("zdt1", "nsga2-hv", 1000, 1, {{0.0, 1.0}});
  other.swap_probability = 0.5;
  EXPECT_EQ(methods_made_after_leaving(other), std::vector<std::string>{"nsga2-hv"});
  const auto remade = read_pareto_run_file(pareto_run_path(dir.path(), "zdt1", 1000, "nsga2-hv", 1));
  ASSERT_TRUE(remade);
  EXPECT_EQ(remade->swap_probability, Nsga2Options{}.swap_probability);
  EXPECT_TRUE(methods_made_after_leaving(*remade).empty()) << "today's run is read back";

  ParetoRunFile before_the_key = *remade;
  before_the_key.swap_probability.reset();
  EXPECT_TRUE(methods_made_after_leaving(before_the_key).empty())
      << "a run from before the key is SBX alone, read back";

  EXPECT_EQ(remade->offspring, remade->population);
  ParetoRunFile half = *remade;
  half.offspring = remade->population / 2;
  EXPECT_EQ(methods_made_after_leaving(half), std::vector<std::string>{"nsga2-hv"});
  ParetoRunFile before_offspring = *remade;
  before_offspring.offspring.reset();
  EXPECT_TRUE(methods_made_after_leaving(before_offspring).empty())
      << "a run from before the offspring key is Deb's generation, read back";
}

TEST(ParetoBenchmark, RefusesUnknownProblemsAndTinyBudgetsNamingTheFlag) {
  ParetoBenchmarkOptions o;
  o.out = "x";
  o.problems = {"zdt9"};
  ASSERT_TRUE(o.validate());
  EXPECT_EQ(*o.validate(), "--problems: \"zdt9\" is not a problem; expected zdt1, zdt2, zdt3, dtlz2, pc-p2p, sc-helix");
  o.problems = {"zdt1"};
  o.budgets = {4};
  EXPECT_EQ(*o.validate(), "--budgets: 4 is below the smallest population (8)");
  o.budgets = {8};
  EXPECT_FALSE(o.validate()) << "the default population fits any budget from 8";
  EXPECT_EQ(nsga2_default_population(30, 8), 8);
  EXPECT_THROW((void)run_nsga2_once(make_pareto_benchmark_problem("zdt1", {}, 1), 7, 1), std::invalid_argument)
      << "7 is below the smallest population";
}

TEST(ParetoBenchmark, EachSurvivalIsItsOwnMethodWithItsOwnFilesAndVerdicts) {
  const TempDir dir("pareto-bench");
  ParetoBenchmarkOptions o;
  o.problems = {"zdt1"};
  o.budgets = {1000};  // 25 generations of 40: long enough for the two survivals to part
  o.seeds = 1;
  o.out = dir.path();
  o.survivals = {Nsga2Survival::Crowding, Nsga2Survival::Hypervolume};
  const std::vector<ParetoRunFile> runs = run_pareto_benchmark(o);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].method, "nsga2");
  EXPECT_EQ(runs[1].method, "nsga2-hv");
  EXPECT_TRUE(fs::exists(pareto_run_path(dir.path(), "zdt1", 1000, "nsga2-hv", 1)));
  // Both runs start from the same population (the survival draws no random number) and part
  // after it: the fronts differ.
  EXPECT_NE(runs[0].front, runs[1].front);
  EXPECT_EQ(runs[1].front, run_nsga2_once(make_pareto_benchmark_problem("zdt1", {}, 1), 1000, 1,
                                          Nsga2Survival::Hypervolume).front);

  write_run(dir.path(), sample_run("zdt1", "pagmo-nsga2", 1000, 1, {{0.0, 9.0}}));
  const std::string md = pareto_report_markdown(score_pareto_runs(dir.path()), "m", "c");
  // The default survival's targets first, then the other's.
  EXPECT_NE(md.find("quadtune NSGA-II, crowding survival"), std::string::npos) << md;
  EXPECT_NE(md.find("The same targets for quadtune's NSGA-II with `survival = \"crowding\"`"), std::string::npos) << md;
  EXPECT_NE(md.find("of 1 met with the crowding survival."), std::string::npos) << md;
}

TEST(ParetoScores, FixOneReferencePerProblemFromAllFrontsAndMarkTheTargets) {
  const TempDir dir("pareto-bench");
  // Nadir over every front of zdt1: (1, 2) -> reference (1.1, 2.2).
  write_run(dir.path(), sample_run("zdt1", "nsga2-hv", 1000, 1, {{0.0, 1.0}, {0.5, 0.5}}));
  write_run(dir.path(), sample_run("zdt1", "nsga2-hv", 1000, 2, {{1.0, 0.0}}));
  write_run(dir.path(), sample_run("zdt1", "pagmo-nsga2", 1000, 1, {{0.0, 2.0}}));
  std::ofstream(dir / "runs" / "zdt1-b1000" / "nsga2-hv-seed3.json.tmp") << "{";  // a run in flight
  std::ofstream(dir / "runs" / "zdt1-b1000" / "optuna-tpe.skipped.json")
      << R"({"problem": "zdt1", "method": "optuna-tpe", "budget": 1000, "reason": "0.5 s per trial"})";

  std::vector<std::string> ignored;
  const ParetoScores s = score_pareto_runs(dir.path(), &ignored);
  EXPECT_TRUE(ignored.empty());
  ASSERT_EQ(s.problems.size(), 1u);
  const ParetoProblemScores& p = s.problems[0];
  EXPECT_EQ(p.nadir, (std::vector<double>{1.0, 2.0}));
  EXPECT_DOUBLE_EQ(p.reference[0], 1.1);
  EXPECT_DOUBLE_EQ(p.reference[1], 2.2);
  ASSERT_EQ(p.budgets.size(), 1u);
  const auto& row = p.budgets[0].second;
  ASSERT_EQ(row.size(), 2u);
  EXPECT_EQ(row[0].method, "nsga2-hv");
  // Seed 1: 1.1 * 1.2 (the strip of (0, 1)) + 0.6 * 0.5 (what (0.5, 0.5) adds below it) = 1.62;
  // seed 2: 0.1 * 2.2 = 0.22.
  ASSERT_EQ(row[0].hypervolumes.size(), 2u);
  EXPECT_NEAR(row[0].hypervolumes[0], 1.62, 1e-12);
  EXPECT_NEAR(row[0].hypervolumes[1], 0.22, 1e-12);
  EXPECT_NEAR(row[0].median, 0.92, 1e-12);
  EXPECT_EQ(row[1].method, "pagmo-nsga2");
  EXPECT_NEAR(row[1].median, 1.1 * 0.2, 1e-12);
  ASSERT_EQ(s.skipped.size(), 1u);

  const std::string md = pareto_report_markdown(s, "a machine", "quadtune bench-pareto");
  EXPECT_NE(md.find("| zdt1 | 1000 | 0.92 | pagmo NSGA-II median 0.22 | **MET** |"), std::string::npos) << md;
  EXPECT_NE(md.find("reference point (1.1, 2.2)"), std::string::npos) << md;
  EXPECT_NE(md.find("zdt1, Optuna TPE, budget 1000: 0.5 s per trial"), std::string::npos) << md;
  EXPECT_NE(md.find("a machine"), std::string::npos);
  EXPECT_EQ(pareto_scores_to_json(s)["problems"][0]["budgets"][0]["target"]["verdict"], "MET");
}

TEST(FrontProximity, DominanceAndTheDistanceInUnitsOfTheFrontsRange) {
  // A front over tracking 0..4 and power 0..2 (ranges 4 and 2).
  const std::vector<std::vector<double>> front = {{0.0, 2.0}, {2.0, 1.0}, {4.0, 0.0}};
  // On the front: distance 0, not dominated (a point equal to a front point is not dominated).
  FrontProximity on = front_proximity(front, {2.0, 1.0});
  EXPECT_FALSE(on.dominated);
  EXPECT_EQ(on.distance, 0.0);
  // Behind (2, 1) by 0.04 in tracking (1 % of 4) and 0.02 in power (1 % of 2): dominated, 1 %.
  FrontProximity behind = front_proximity(front, {2.04, 1.02});
  EXPECT_TRUE(behind.dominated);
  EXPECT_NEAR(behind.distance, 0.01, 1e-12);
  // Ahead of the front (a better optimizer than the front's): not dominated; its distance is
  // to the nearest point by the larger of the two scaled gaps: max(0.4 / 4, 0.2 / 2) = 0.1.
  FrontProximity ahead = front_proximity(front, {1.6, 0.8});
  EXPECT_FALSE(ahead.dominated);
  EXPECT_NEAR(ahead.distance, 0.1, 1e-12);
  // A one-point front has no range: distances are absolute.
  EXPECT_NEAR(front_proximity({{1.0, 1.0}}, {1.5, 0.5}).distance, 0.5, 1e-12);
  EXPECT_TRUE(std::isinf(front_proximity({}, {1.0, 1.0}).distance));
}

TEST(ParetoScores, TheSumOptimumIsCheckedAgainstTheLargestBudgetsFronts) {
  const TempDir dir("pareto-sum");
  auto job_run = [](long budget, std::uint64_t seed, std::vector<std::vector<double>> front) {
    ParetoRunFile r = sample_run("pc-p2p", "nsga2-hv", budget, seed, std::move(front));
    r.objectives = {"tracking", "electrical"};
    return r;
  };
  // At 1000 a poor front (ignored: not the largest budget), at 5000 two seeds' fronts.
  write_run(dir.path(), job_run(1000, 1, {{3.0, 3.0}}));
  write_run(dir.path(), job_run(5000, 1, {{0.0, 2.0}, {2.0, 1.0}, {4.0, 0.0}}));
  write_run(dir.path(), job_run(5000, 2, {{0.0, 2.0}, {2.02, 1.0}, {4.0, 0.0}}));
  ParetoRunFile so = job_run(6000, 1, {{2.0, 1.0}});
  so.method = "sum-optimum";
  so.budget = 6000;
  so.evaluations = 7;
  write_pareto_run_file(sum_optimum_path(dir.path(), "pc-p2p"), so);

  const ParetoScores s = score_pareto_runs(dir.path());
  ASSERT_EQ(s.problems.size(), 1u);
  ASSERT_TRUE(s.problems[0].sum_optimum.has_value());
  const SumOptimumCheck& c = *s.problems[0].sum_optimum;
  EXPECT_EQ(c.budget, 5000);
  ASSERT_EQ(c.seeds.size(), 2u);
  EXPECT_EQ(c.seeds[0].proximity.distance, 0.0);
  EXPECT_NEAR(c.seeds[1].proximity.distance, 0.005, 1e-12);  // 0.02 of a range of 4
  EXPECT_NEAR(c.median_distance, 0.0025, 1e-12);
  EXPECT_TRUE(c.met);
  // The sum optimum is not a front to score: one method in the table, nsga2-hv.
  EXPECT_EQ(s.problems[0].budgets.back().second.size(), 1u);
  const std::string md = pareto_report_markdown(s, "m", "c");
  EXPECT_NE(md.find("| pc-p2p | tracking 2, electrical 1 | 3 | 7 | 5000 | no | 0 %, 0.5 % | 0.25 % | **MET** |"),
            std::string::npos) << md;

  // A front point that dominates it fails the check, however near.
  write_run(dir.path(), job_run(5000, 3, {{1.99, 0.99}, {4.0, 0.0}, {0.0, 2.0}}));
  const ParetoScores t = score_pareto_runs(dir.path());
  EXPECT_TRUE(t.problems[0].sum_optimum->seeds[2].proximity.dominated);
  EXPECT_FALSE(t.problems[0].sum_optimum->met);
}

TEST(ParetoScores, MedianOfAnEvenCountIsTheMeanOfTheMiddleTwo) {
  EXPECT_EQ(median_of({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(median_of({4.0, 1.0, 2.0, 3.0}), 2.5);
  EXPECT_THROW((void)median_of(std::vector<double>{}), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
