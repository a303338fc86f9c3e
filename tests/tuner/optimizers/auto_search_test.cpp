#include "tuner/optimizers/auto_search.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "tuner/evaluation/batch_evaluator.hpp"
#include "tuner/optimizers/cma_es.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/benchmark/test_functions.hpp"
#include "optimizer_runs.hpp"

namespace quadtune {
namespace {

using Batch = std::vector<Eigen::VectorXd>;

using Recorder = testing::BatchRecorder;
using testing::expect_same_optimizer_run;

StopCriteria evals(long n) { return testing::evaluations_budget(n); }

TestFunction shifted(const char* name, int dim) {
  TestFunction f = make_test_function(name, dim);
  f.shift = Eigen::VectorXd::Constant(dim, 0.15 * (f.upper - f.lower));
  return f;
}

/// auto as it was before its local phase was batched: Subplex, one point at a time.
AutoOptions serial() {
  AutoOptions o;
  o.batch = 1;
  return o;
}

/// Half of the budget to the local phase: both phases run on a problem where Subplex does not
/// converge, for the tests of how phases hand over (not of the default rule).
AutoOptions half_local() {
  AutoOptions o = serial();
  o.local_share = 0.5;
  return o;
}

TEST(AutoPlan, ByDefaultImplicitFilteringStartsThenASmallStepCmaesThenBipop) {
  // 15 gains: implicit filtering for 20 (15 + 1) = 320 evaluations in stencils of 8 (blocks of
  // 4 gains), the polish (sigma 0.05, populations of 8, no restarts) for the rest, BIPOP for
  // what it leaves.
  for (long budget : {1500L, 6000L}) {
    const auto p = auto_plan({}, 15, budget);
    ASSERT_EQ(p.size(), 3u);
    EXPECT_EQ(p[0].algorithm, "implicit-filtering");
    EXPECT_EQ(p[0].batch, 8);
    EXPECT_TRUE(p[0].local);
    EXPECT_EQ(p[0].evaluations, 320);
    EXPECT_EQ(p[1].algorithm, "cmaes");
    EXPECT_EQ(p[1].batch, 8);
    EXPECT_EQ(p[1].evaluations, budget - 320);
    EXPECT_DOUBLE_EQ(p[1].sigma0, 0.05);
    EXPECT_FALSE(p[1].restarts);
    EXPECT_EQ(p[2].algorithm, "cmaes");
    EXPECT_EQ(p[2].batch, 12);
    EXPECT_EQ(p[2].evaluations, 0) << "only what a converged polish leaves";
    EXPECT_DOUBLE_EQ(p[2].sigma0, 0.1);
    EXPECT_TRUE(p[2].restarts);
  }
  // A budget at the floor, or a rest below one polish generation: implicit filtering alone.
  EXPECT_EQ(auto_plan({}, 15, 300)[0].evaluations, 300);
  EXPECT_EQ(auto_plan({}, 15, 327)[0].evaluations, 327);
  EXPECT_EQ(auto_plan({}, 15, 328)[0].evaluations, 320);
  AutoOptions o;
  o.batch = 6;
  EXPECT_EQ(auto_plan(o, 15, 300)[0].batch, 6);
  o.batch = 100;
  EXPECT_EQ(auto_plan(o, 15, 300)[0].batch, 8) << "a batch is never more than a stencil";
  o.local_block = 0;
  EXPECT_EQ(auto_plan(o, 15, 300)[0].batch, 30) << "local_block = 0: one stencil of all 2n points";
  o.local_block = 40;
  EXPECT_EQ(auto_plan(o, 15, 300)[0].batch, 30) << "a block larger than n is all of them";
}

TEST(AutoPlan, GlobalStartBaseBeginsTheGlobalPhaseAtTheStartWithCmaesOwnStepAfterAStallingPolish) {
  AutoOptions o;
  for (const AutoPhase& p : auto_plan(o, 15, 6000)) {
    EXPECT_FALSE(p.from_start) << "the default: every later phase from the best point so far";
    EXPECT_EQ(p.stall_generations, 0);
  }
  o.global_start = AutoGlobalStart::Base;
  const auto p = auto_plan(o, 15, 6000);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_FALSE(p[0].from_start);
  EXPECT_EQ(p[1].stall_generations, kAutoPolishStallGenerations) << "the polish ends when it stalls";
  EXPECT_FALSE(p[1].from_start);
  EXPECT_DOUBLE_EQ(p[1].sigma0, 0.05);
  EXPECT_TRUE(p[2].from_start);
  EXPECT_DOUBLE_EQ(p[2].sigma0, CmaesOptions{}.sigma0);
  EXPECT_TRUE(p[2].restarts);
  o.batch = 1;  // the serial plan: Subplex, then the global phase from the start
  const auto q = auto_plan(o, 15, 6000);
  ASSERT_EQ(q.size(), 2u);
  EXPECT_TRUE(q[1].from_start);
  EXPECT_DOUBLE_EQ(q[1].sigma0, CmaesOptions{}.sigma0);
}

TEST(AutoSearchRun, GlobalStartBaseHandsAStalledPolishsRestToCmaesFromTheStartPoint) {
  // A bowl on a floor of 10: the polish's relative progress falls below 1e-7 long before
  // CMA-ES's own criteria end it, so it stalls; the global phase then samples around x0, far
  // from the bowl's centre c where the polish ended.
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(4, 0.7);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 0.2);
  Recorder rec{[&](const Eigen::VectorXd& u) { return 10.0 + (u - c).squaredNorm(); }, {}, {}};
  AutoOptions o;
  o.global_start = AutoGlobalStart::Base;
  AutoSearch a(o, 5);
  const OptimizerResult r = a.minimize(rec.objective(), 4, x0, evals(4000), {});
  ASSERT_EQ(a.phases_run().size(), 3u) << r.message;
  EXPECT_NE(r.message.find("cmaes: " + std::to_string(a.phases_run()[1].evaluations) + " evaluations (stagnation)"),
            std::string::npos)
      << r.message;
  EXPECT_TRUE(a.phases_run()[2].from_start);
  EXPECT_GT(a.phases_run()[2].evaluations, 0);
  // The global phase's first population: around x0, not around the polish's point.
  long seen = a.phases_run()[0].evaluations + a.phases_run()[1].evaluations;
  std::size_t b = 0;
  for (long n = 0; n < seen; ++b) n += static_cast<long>(rec.batches[b].size());
  ASSERT_LT(b, rec.batches.size());
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(4);
  for (const Eigen::VectorXd& x : rec.batches[b]) mean += x;
  mean /= static_cast<double>(rec.batches[b].size());
  EXPECT_LT((mean - x0).norm(), (mean - c).norm()) << "mean " << mean.transpose();
  EXPECT_LE(r.best_cost, rec.best_within(seen)) << "the best so far is kept";
  // The default on the same problem: the polish runs until CMA-ES's own criteria end it.
  Recorder same{rec.f, {}, {}};
  AutoSearch d(AutoOptions{}, 5);
  const OptimizerResult rd = d.minimize(same.objective(), 4, x0, evals(4000), {});
  EXPECT_EQ(rd.message.find("(stagnation)"), std::string::npos) << rd.message;
}

TEST(AutoSearchRun, TheBatchedPlanHandsImplicitFilteringsBestToThePolishInPopulationsOfEight) {
  Recorder rec{shifted("rosenbrock", 4), {}, {}};
  AutoSearch a(AutoOptions{}, 3);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 0.3);
  const OptimizerResult r = a.minimize(rec.objective(), 4, x0, evals(600), {});
  ASSERT_GE(a.phases_run().size(), 2u) << r.message;
  EXPECT_EQ(a.phases_run()[0].algorithm, "implicit-filtering");
  EXPECT_LE(a.phases_run()[0].evaluations, 100);  // 20 (4 + 1)
  EXPECT_EQ(a.phases_run()[1].algorithm, "cmaes");
  EXPECT_FALSE(a.phases_run()[1].restarts);
  long sum = 0;
  for (const AutoPhase& p : a.phases_run()) sum += p.evaluations;
  EXPECT_EQ(sum, r.evaluations);
  EXPECT_LE(r.evaluations, 600);
  EXPECT_EQ(rec.batches.front().front(), x0);
  // After implicit filtering's batches, the polish asks whole populations of 8.
  long seen = 0;
  std::size_t b = 0;
  for (; seen < a.phases_run()[0].evaluations; ++b) seen += static_cast<long>(rec.batches[b].size());
  ASSERT_LT(b, rec.batches.size());
  EXPECT_EQ(rec.batches[b].size(), 8u);
  // The polish starts from implicit filtering's best: it never ends above it.
  EXPECT_LE(r.best_cost, rec.best_within(a.phases_run()[0].evaluations));
}

TEST(AutoPlan, TheLocalMethodHasTheWholeBudgetAndCmaesWhatItLeaves) {
  for (long budget : {300L, 1500L, 6000L}) {
    const auto p = auto_plan(serial(), 15, budget);
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p[0].algorithm, "LN_SBPLX");
    EXPECT_EQ(p[0].batch, 1);
    EXPECT_EQ(p[0].evaluations, budget);
    EXPECT_EQ(p[1].algorithm, "cmaes");
    EXPECT_EQ(p[1].evaluations, 0) << "only what a converged Subplex leaves";
  }
}

TEST(AutoPlan, ALocalShareSplitsALargeBudgetAboveTheFloor) {
  AutoOptions o = serial();
  o.local_share = 0.5;
  // 15 gains: the local floor is 20 (15 + 1) = 320 evaluations.
  const auto p = auto_plan(o, 15, 1500);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].evaluations, 750);  // half of the budget beats the floor
  EXPECT_EQ(p[1].evaluations, 750);
  const auto q = auto_plan(o, 15, 500);
  EXPECT_EQ(q[0].evaluations, 320);  // the floor beats half of the budget
  EXPECT_EQ(q[1].evaluations, 180);
  EXPECT_EQ(auto_plan(o, 15, 300)[0].evaluations, 300);  // the floor is capped by the budget
}

TEST(AutoPlan, ARestBelowOneCmaesGenerationStaysWithTheLocalMethod) {
  // lambda(15) = 4 + floor(3 ln 15) = 12; 330 - 320 = 10 < 12.
  ASSERT_EQ(cmaes_default_lambda(15), 12);
  AutoOptions o = serial();
  o.local_share = 0.1;
  const auto p = auto_plan(o, 15, 330);
  EXPECT_EQ(p[0].evaluations, 330);
  EXPECT_EQ(p[1].evaluations, 0);
  EXPECT_EQ(auto_plan(o, 15, 332)[0].evaluations, 320);
}

TEST(AutoSearchRun, ASubplexThatUsesTheWholeBudgetLeavesCmaesNothing) {
  // Rosenbrock in 10-D does not converge to xtol 1e-6 in 200 evaluations.
  Recorder rec{shifted("rosenbrock", 10), {}, {}};
  AutoSearch a(serial(), 1);
  const OptimizerResult r = a.minimize(rec.objective(), 10, std::nullopt, evals(200), {});
  EXPECT_EQ(r.evaluations, 200);
  ASSERT_EQ(a.phases_run().size(), 1u);
  EXPECT_EQ(a.phases_run()[0].algorithm, "LN_SBPLX");
}

TEST(AutoSearchRun, ASubplexThatConvergesEarlyHandsTheRestToCmaes) {
  // The sphere in 4-D converges in a few hundred evaluations.
  Recorder rec{shifted("sphere", 4), {}, {}};
  AutoSearch a(serial(), 1);
  const OptimizerResult r = a.minimize(rec.objective(), 4, std::nullopt, evals(5000), {});
  ASSERT_EQ(a.phases_run().size(), 2u) << r.message;
  EXPECT_LT(a.phases_run()[0].evaluations, 5000);
  EXPECT_EQ(a.phases_run()[1].algorithm, "cmaes");
  EXPECT_LE(a.phases_run()[0].evaluations + a.phases_run()[1].evaluations, 5000);
  EXPECT_GT(a.phases_run()[1].evaluations, 0);
}

TEST(AutoPlan, AWallClockBudgetCapsOnlyTheLocalPhase) {
  const auto p = auto_plan(serial(), 4, 0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].evaluations, 100);
  EXPECT_EQ(p[1].evaluations, 0);
}

TEST(AutoOptions, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_FALSE(AutoOptions{}.validate());
  AutoOptions o;
  o.local_algorithm = "GN_DIRECT";
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("auto.local_algorithm = GN_DIRECT: expected one of LN_"), std::string::npos);
  o = {};
  o.refine_sigma = 0.0;
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("refine_sigma"), std::string::npos);
  EXPECT_THROW(AutoSearch(o, 1), std::invalid_argument);
}

TEST(AutoSearch, IsRegisteredAndIsTheDefaultAlgorithm) {
  const OptimizerEntry* e = find_optimizer("AUTO");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->name, "auto");
  EXPECT_EQ(e->keys, (std::vector<std::string>{"batch", "local_scale", "local_block", "global_start"}));
  EXPECT_EQ(make_optimizer("auto", {})->name(), "auto");
  EXPECT_NE(optimizer_markdown().find("| `algorithm` | string | `\"auto\"` (`\"nsga2\"` with objective.mode = `\"pareto\"`) |"), std::string::npos);
}

TEST(AutoSearch, GenerationsCountOnFromPhaseToPhaseAndEndTheRun) {
  // 4-D: the local floor is 100 evaluations in records of 15, then CMA-ES generations of 8
  // until 12 generations in all.
  StopCriteria g;
  g.max_generations = 12;
  AutoSearch a(serial(), 1);
  Recorder r{shifted("rosenbrock", 4), {}, {}};
  const OptimizerResult res = a.minimize(r.objective(), 4, std::nullopt, g, {});
  EXPECT_EQ(res.reason, StopReason::MaxGenerations) << res.message;
  EXPECT_EQ(res.generations, 12);
  ASSERT_EQ(a.phases_run().size(), 2u) << res.message;
  EXPECT_EQ(a.phases_run()[0].evaluations, 100);
  EXPECT_GT(a.phases_run()[1].evaluations, 0);
  EXPECT_EQ(a.phases_run()[1].evaluations % cmaes_default_lambda(4), 0);

  // Fewer generations than the local phase has: the run ends in it.
  g.max_generations = 1;
  Recorder one{shifted("rosenbrock", 4), {}, {}};
  const OptimizerResult short_run = a.minimize(one.objective(), 4, std::nullopt, g, {});
  EXPECT_EQ(short_run.reason, StopReason::MaxGenerations);
  EXPECT_EQ(short_run.evaluations, 15);
  EXPECT_EQ(a.phases_run().size(), 1u);
}

TEST(AutoSearch, RunsTheLocalPhaseFromX0ThenCmaesFromItsBestWithinTheBudget) {
  Recorder r{shifted("rosenbrock", 4), {}, {}};
  AutoSearch a(half_local(), 5);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 0.3);
  const OptimizerResult res = a.minimize(r.objective(), 4, x0, evals(600), {});
  ASSERT_EQ(a.phases_run().size(), 2u);
  EXPECT_EQ(a.phases_run()[0].algorithm, "LN_SBPLX");
  EXPECT_EQ(a.phases_run()[1].algorithm, "cmaes");
  EXPECT_LE(a.phases_run()[0].evaluations, 300);  // max(20 * 5, 0.5 * 600)
  EXPECT_EQ(a.phases_run()[0].evaluations + a.phases_run()[1].evaluations, res.evaluations);
  EXPECT_LE(res.evaluations, 600);
  EXPECT_EQ(r.batches.front().front(), x0);  // the local method starts at x0
  // The local phase asks one point at a time; CMA-ES whole generations.
  const long local = a.phases_run()[0].evaluations;
  long seen = 0;
  std::size_t b = 0;
  for (; seen < local; ++b) {
    EXPECT_EQ(r.batches[b].size(), 1u);
    seen += static_cast<long>(r.batches[b].size());
  }
  ASSERT_LT(b, r.batches.size());
  EXPECT_EQ(r.batches[b].size(), static_cast<std::size_t>(cmaes_default_lambda(4)));
  // The history is one sequence: evaluations and generations increase, best never rises.
  for (std::size_t i = 1; i < res.history.size(); ++i) {
    EXPECT_GT(res.history[i].evaluations, res.history[i - 1].evaluations);
    EXPECT_GT(res.history[i].generation, res.history[i - 1].generation);
    EXPECT_LE(res.history[i].best, res.history[i - 1].best);
  }
  EXPECT_EQ(res.history.back().evaluations, res.evaluations);
  EXPECT_EQ(res.history.back().best, res.best_cost);
  EXPECT_EQ(r.f(res.best_unit), res.best_cost);
  EXPECT_NE(res.message.find("auto: LN_SBPLX: "), std::string::npos) << res.message;
}

TEST(AutoSearch, CmaesRefinesWhatTheLocalPhaseLeft) {
  // Rastrigin: the local method stalls in a local minimum; the CMA-ES phase goes on from it.
  Recorder r{shifted("rastrigin", 4), {}, {}};
  AutoSearch a(serial(), 2);
  const OptimizerResult res = a.minimize(r.objective(), 4, std::nullopt, evals(3000), {});
  double after_local = INFINITY;
  long seen = 0;
  for (std::size_t b = 0; b < r.batches.size() && seen < a.phases_run()[0].evaluations; ++b) {
    for (double c : r.costs[b]) after_local = std::min(after_local, c);
    seen += static_cast<long>(r.batches[b].size());
  }
  EXPECT_LT(res.best_cost, after_local);
}

TEST(AutoSearch, SameSeedSameRunAtOneAndTwoThreads) {
  const TestFunction f = shifted("rastrigin", 6);
  BatchEvaluator one([&](const Eigen::VectorXd& u) { return f(u); }, {1, 1e12});
  BatchEvaluator two([&](const Eigen::VectorXd& u) { return f(u); }, {2, 1e12});
  AutoSearch a(serial(), 11);
  const OptimizerResult x = a.minimize(one.objective(), 6, std::nullopt, evals(1500), {});
  const OptimizerResult y = a.minimize(two.objective(), 6, std::nullopt, evals(1500), {});
  expect_same_optimizer_run(x, y);
  AutoSearch other(serial(), 12);
  const OptimizerResult z = other.minimize(one.objective(), 6, std::nullopt, evals(1500), {});
  // The seed reaches the CMA-ES phase: its generations differ.
  ASSERT_FALSE(z.history.empty());
  EXPECT_NE(z.history.back().median, x.history.back().median);
}

TEST(AutoSearch, AResumedRunReplaysToTheUninterruptedResult) {
  const TestFunction f = shifted("rosenbrock", 4);
  AutoSearch a(half_local(), 7);
  Recorder full{f, {}, {}};
  const OptimizerResult whole = a.minimize(full.objective(), 4, std::nullopt, evals(1200), {});
  // Interrupted in the CMA-ES phase, past the local one's batches.
  const std::size_t cut_at = full.batches.size() - 5;
  Recorder first{f, {}, {}};
  RunHooks stop;
  stop.should_stop = [&] { return first.batches.size() >= cut_at; };
  const OptimizerResult cut = a.minimize(first.objective(), 4, std::nullopt, evals(1200), stop);
  ASSERT_EQ(cut.reason, StopReason::Interrupted);
  ASSERT_EQ(a.phases_run().size(), 2u);

  testing::ReplayThenLive replay{first, f};
  const OptimizerResult resumed = a.minimize(replay.objective(), 4, std::nullopt, evals(1200), {});
  EXPECT_GT(replay.live, 0);
  expect_same_optimizer_run(resumed, whole);
}

TEST(AutoSearch, TheTargetEndsTheWholeRunInTheLocalPhase) {
  StopCriteria t = evals(5000);
  t.target_cost = 1e-2;
  Recorder r{shifted("sphere", 3), {}, {}};
  AutoSearch a(serial(), 3);
  const OptimizerResult res = a.minimize(r.objective(), 3, std::nullopt, t, {});
  EXPECT_EQ(res.reason, StopReason::TargetReached);
  EXPECT_EQ(a.phases_run().size(), 1u);
  EXPECT_LE(res.best_cost, 1e-2);
}

TEST(AutoSearch, AThrowingObjectiveFailsTheRunWithThePhaseNamed) {
  AutoSearch a(serial(), 3);
  long n = 0;
  const OptimizerResult res = a.minimize(
      [&](const Batch& p, std::vector<double>& c) {
        if (++n == 50) throw std::runtime_error("simulator exploded");
        for (std::size_t i = 0; i < p.size(); ++i) c[i] = p[i].squaredNorm();
      },
      3, std::nullopt, evals(500), {});
  EXPECT_EQ(res.reason, StopReason::Failed);
  EXPECT_NE(res.message.find("LN_SBPLX"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("simulator exploded"), std::string::npos) << res.message;
  EXPECT_EQ(a.phases_run().size(), 1u);
}

TEST(AutoSearch, TheBatchedLocalPhaseAsksForTheStartThenStencilsOfABlockOfFourGains) {
  Recorder r{shifted("rosenbrock", 5), {}, {}};
  AutoSearch a({}, 1);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(5, 0.3);
  const OptimizerResult res = a.minimize(r.objective(), 5, x0, evals(400), {});
  EXPECT_EQ(res.evaluations, 400);
  ASSERT_GE(a.phases_run().size(), 1u);
  EXPECT_EQ(a.phases_run()[0].algorithm, "implicit-filtering");
  EXPECT_EQ(r.batches[0], std::vector<Eigen::VectorXd>{x0});
  EXPECT_EQ(r.batches[1].size(), 8u) << "2 x 4 points: the first block";
  EXPECT_NE(res.message.find("auto: implicit-filtering: "), std::string::npos) << res.message;
}

TEST(AutoSearch, TheResultDoesNotDependOnTheBatchSizeNorOnTheThreadCount) {
  const TestFunction f = shifted("rastrigin", 6);
  BatchEvaluator one([&](const Eigen::VectorXd& u) { return f(u); }, {1, 1e12});
  BatchEvaluator two([&](const Eigen::VectorXd& u) { return f(u); }, {2, 1e12});
  AutoOptions split;
  split.batch = 5;
  // Rastrigin stalls the local phase early, so the CMA-ES phase runs too.
  const OptimizerResult x = AutoSearch({}, 11).minimize(one.objective(), 6, std::nullopt, evals(1500), {});
  const OptimizerResult y = AutoSearch({}, 11).minimize(two.objective(), 6, std::nullopt, evals(1500), {});
  const OptimizerResult z = AutoSearch(split, 11).minimize(two.objective(), 6, std::nullopt, evals(1500), {});
  expect_same_optimizer_run(x, y);
  EXPECT_EQ(x.best_cost, z.best_cost);
  EXPECT_EQ(x.best_unit, z.best_unit);
  EXPECT_EQ(x.evaluations, z.evaluations);
}

TEST(AutoSearch, ABatchedRunResumesByReplay) {
  const TestFunction f = shifted("rastrigin", 4);
  AutoSearch a({}, 7);
  Recorder full{f, {}, {}};
  const OptimizerResult whole = a.minimize(full.objective(), 4, std::nullopt, evals(1200), {});
  ASSERT_EQ(a.phases_run().size(), 2u) << whole.message;
  const std::size_t cut_at = full.batches.size() - 3;
  Recorder first{f, {}, {}};
  RunHooks stop;
  stop.should_stop = [&] { return first.batches.size() >= cut_at; };
  const OptimizerResult cut = a.minimize(first.objective(), 4, std::nullopt, evals(1200), stop);
  ASSERT_EQ(cut.reason, StopReason::Interrupted);
  testing::ReplayThenLive replay{first, f};
  const OptimizerResult resumed = a.minimize(replay.objective(), 4, std::nullopt, evals(1200), {});
  EXPECT_GT(replay.live, 0);
  expect_same_optimizer_run(resumed, whole);
}

TEST(AutoOptions, TheDefaultBatchIsSubplexWhenAnEvaluationFillsTheLanesAndStencilsOtherwise) {
  EXPECT_EQ(AutoOptions{}.batch, kAutoBatchByCases);
  EXPECT_EQ(resolve_auto_batch({}, 1).batch, 0);
  EXPECT_EQ(resolve_auto_batch({}, 7).batch, 0);
  EXPECT_EQ(resolve_auto_batch({}, 8).batch, 1);
  EXPECT_EQ(resolve_auto_batch({}, 64).batch, 1);
  AutoOptions given;
  given.batch = 0;
  EXPECT_EQ(resolve_auto_batch(given, 64).batch, 0) << "a batch the job gives is kept";
  given.batch = 1;
  EXPECT_EQ(resolve_auto_batch(given, 1).batch, 1);
}

TEST(AutoOptions, BatchAndLocalScaleAreCheckedWithTheirKeys) {
  AutoOptions o;
  o.batch = -2;
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("optimizer.batch = -2"), std::string::npos) << *o.validate();
  o = {};
  o.local_scale = 0.7;
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("optimizer.local_scale = 0.7"), std::string::npos) << *o.validate();
}

}  // namespace
}  // namespace quadtune
