#include "tuner/optimizers/cuckoo_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "tuner/evaluation/batch_evaluator.hpp"
#include "tuner/optimizers/levy.hpp"
#include "tuner/benchmark/test_functions.hpp"
#include "optimizer_runs.hpp"

namespace quadtune {
namespace {

using Batch = std::vector<Eigen::VectorXd>;

/// A BatchObjective that keeps every batch it is asked for, with the costs it returned.
struct Recorder {
  std::function<double(const Eigen::VectorXd&)> f;
  std::vector<Batch> batches;
  std::vector<std::vector<double>> costs;

  BatchObjective objective() {
    return [this](const Batch& points, std::vector<double>& c) {
      batches.push_back(points);
      for (std::size_t i = 0; i < points.size(); ++i) c[i] = f(points[i]);
      costs.push_back(c);
    };
  }
};

double shifted_sphere(const Eigen::VectorXd& u) {
  return (u.array() - 0.3).square().sum();
}

StopCriteria generations(long g) {
  StopCriteria s;
  s.max_generations = g;
  return s;
}

std::size_t first_argmin(const std::vector<double>& f) {
  return static_cast<std::size_t>(std::min_element(f.begin(), f.end()) - f.begin());
}

// --- options and criteria -------------------------------------------------------------

TEST(CuckooOptions, DefaultsAreValidAndThePapers) {
  const CuckooOptions o;
  EXPECT_FALSE(o.validate());
  EXPECT_EQ(o.nests, 15);
  EXPECT_EQ(o.pa, 0.5);
  EXPECT_EQ(o.beta, 1.5);
  EXPECT_EQ(o.alpha, 0.01);
}

TEST(CuckooOptions, ValidateGivesTheFieldValueAndRange) {
  CuckooOptions o;
  o.nests = 3;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.nests = 3: must be at least 5");
  o = {};
  o.pa = 1.5;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.pa = 1.5: must be in [0, 1]");
  o = {};
  o.beta = 2.0;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.beta = 2: must be in (0, 2)");
  o = {};
  o.alpha = 0.0;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.alpha = 0: must be finite and > 0");
  o = {};
  o.nests = 4;
  EXPECT_THROW(CuckooSearch(o, 1), std::invalid_argument);
}

TEST(StopCriteria, DefaultsNeedABudgetSoThatARunEnds) {
  StopCriteria s;
  EXPECT_EQ(s.validate().value_or(""),
            "budget: none of max_evaluations, max_generations, wall_seconds is set: set at least "
            "one so that the run ends");
  s.wall_seconds = 10.0;
  EXPECT_FALSE(s.validate());
  s.max_evaluations = -1;
  EXPECT_EQ(s.validate().value_or(""), "budget.max_evaluations = -1: must be at least 0 (0 = no limit)");
  s.max_evaluations = 0;
  s.stagnation_tolerance = -1.0;
  EXPECT_EQ(s.validate().value_or(""), "budget.stagnation_tolerance = -1: must be finite and >= 0");
}

TEST(StopReason, NamesRoundTrip) {
  for (StopReason r : {StopReason::MaxEvaluations, StopReason::MaxGenerations, StopReason::TargetReached,
                       StopReason::WallClock, StopReason::Stagnation, StopReason::Interrupted,
                       StopReason::Converged, StopReason::Failed})
    EXPECT_EQ(stop_reason_from_name(stop_reason_name(r)), r);
  EXPECT_STREQ(stop_reason_name(StopReason::MaxEvaluations), "max_evaluations");
  OptimizerResult r;
  r.reason = StopReason::MaxEvaluations;
  r.evaluations = 2985;
  StopCriteria s;
  s.max_evaluations = 3000;
  EXPECT_EQ(stop_reason_sentence(r, s), "the evaluation budget of 3000 was used (2985 evaluations)");
}

// --- structure --------------------------------------------------------------------------

TEST(CuckooSearch, EvaluatesExactlyNPlusTwoNGPointsAfterGGenerations) {
  CuckooOptions o;
  o.nests = 7;
  Recorder rec{shifted_sphere, {}, {}};
  CuckooSearch cs(o, 5);
  const OptimizerResult r = cs.minimize(rec.objective(), 3, std::nullopt, generations(11), {});
  long points = 0;
  for (const auto& b : rec.batches) {
    EXPECT_EQ(b.size(), 7u);
    points += static_cast<long>(b.size());
  }
  EXPECT_EQ(points, 7 + 2 * 7 * 11);
  EXPECT_EQ(r.evaluations, 7 + 2 * 7 * 11);
  EXPECT_EQ(r.generations, 11);
  EXPECT_EQ(r.reason, StopReason::MaxGenerations);
  ASSERT_EQ(r.history.size(), 1u + 2u * 11u);
  EXPECT_EQ(r.history.back().evaluations, r.evaluations);
  EXPECT_EQ(r.history.back().generation, 11);
  EXPECT_EQ(r.history.front().generation, 0);
}

// With a constant cost every trial ties, and ties replace: the nests move. With pa = 1 the
// discovery phase proposes the nests themselves, so its batch shows the nests.
TEST(CuckooSearch, TiesReplaceSoNestsMoveUnderAConstantCost) {
  CuckooOptions o;
  o.pa = 1.0;
  Recorder rec{[](const Eigen::VectorXd&) { return 1.0; }, {}, {}};
  CuckooSearch cs(o, 9);
  (void)cs.minimize(rec.objective(), 2, std::nullopt, generations(2), {});
  ASSERT_EQ(rec.batches.size(), 5u);
  const Batch& init = rec.batches[0];
  const Batch& levy = rec.batches[1];
  const Batch& discovery = rec.batches[2];
  int moved = 0;
  for (std::size_t i = 0; i < init.size(); ++i) {
    EXPECT_EQ(discovery[i], levy[i]) << "nest " << i << " did not take its tied trial";
    moved += levy[i] != init[i];
  }
  EXPECT_GE(moved, 10);  // all but the best (nest 0 under ties) move
  EXPECT_EQ(levy[0], init[0]);
}

// The test keeps its own copy of the nests by the rule "trial j replaces nest j when its
// cost is <= nest j's" and checks the optimizer agrees: the discovery batch with pa = 1
// is exactly the nests, and the Lévy trial of the best nest is the best nest itself.
TEST(CuckooSearch, ATrialCompetesOnlyWithItsOwnSlotAndTheBestNestStaysPut) {
  for (double pa : {1.0, 0.5}) {
    CuckooOptions o;
    o.pa = pa;
    // Coarse steps make ties common.
    Recorder rec{[](const Eigen::VectorXd& u) { return std::floor(8.0 * shifted_sphere(u)); }, {}, {}};
    CuckooSearch cs(o, 3);
    (void)cs.minimize(rec.objective(), 2, std::nullopt, generations(20), {});
    ASSERT_EQ(rec.batches.size(), 41u);
    Batch nests = rec.batches[0];
    std::vector<double> cost = rec.costs[0];
    for (std::size_t b = 1; b < rec.batches.size(); ++b) {
      const bool levy_phase = b % 2 == 1;
      const Batch& trial = rec.batches[b];
      if (levy_phase) {
        const std::size_t best = first_argmin(cost);
        EXPECT_EQ(trial[best], nests[best]) << "batch " << b;
      } else if (pa == 1.0) {
        for (std::size_t i = 0; i < nests.size(); ++i) EXPECT_EQ(trial[i], nests[i]) << "batch " << b;
      }
      for (std::size_t i = 0; i < nests.size(); ++i) {
        if (rec.costs[b][i] <= cost[i]) {
          nests[i] = trial[i];
          cost[i] = rec.costs[b][i];
        }
      }
    }
  }
}

TEST(CuckooSearch, EveryEvaluatedPointIsInsideTheUnitCube) {
  CuckooOptions o;
  o.alpha = 5.0;  // long flights, so clipping is exercised
  o.pa = 0.0;
  Recorder rec{shifted_sphere, {}, {}};
  CuckooSearch cs(o, 11);
  (void)cs.minimize(rec.objective(), 4, Eigen::VectorXd::Ones(4), generations(30), {});
  long on_bound = 0;
  for (const auto& b : rec.batches)
    for (const auto& x : b) {
      EXPECT_TRUE((x.array() >= 0.0).all() && (x.array() <= 1.0).all());
      on_bound += (x.array() == 0.0).count() + (x.array() == 1.0).count();
    }
  EXPECT_GT(on_bound, 0);
}

TEST(CuckooSearch, StartPointBecomesNestZero) {
  Recorder rec{shifted_sphere, {}, {}};
  CuckooSearch cs({}, 4);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(3, 0.25);
  (void)cs.minimize(rec.objective(), 3, x0, generations(1), {});
  EXPECT_EQ(rec.batches[0][0], x0);
  // The other nests are the ones a run without x0 draws.
  Recorder plain{shifted_sphere, {}, {}};
  (void)cs.minimize(plain.objective(), 3, std::nullopt, generations(1), {});
  EXPECT_EQ(rec.batches[0][1], plain.batches[0][1]);
  EXPECT_NE(rec.batches[0][0], plain.batches[0][0]);
}

// Pins the documented order of the random draws by rebuilding the first generation.
TEST(CuckooSearch, FirstGenerationFollowsTheDocumentedFormulasAndDrawOrder) {
  const int d = 3;
  const std::uint64_t seed = 77;
  CuckooOptions o;
  Recorder rec{shifted_sphere, {}, {}};
  CuckooSearch cs(o, seed);
  (void)cs.minimize(rec.objective(), d, std::nullopt, generations(1), {});
  ASSERT_EQ(rec.batches.size(), 3u);

  const auto n = static_cast<std::size_t>(o.nests);
  Rng rng(seed);
  Batch nests(n, Eigen::VectorXd::Zero(d));
  for (auto& x : nests)
    for (int j = 0; j < d; ++j) x[j] = rng.uniform();
  std::vector<double> cost(n);
  for (std::size_t i = 0; i < n; ++i) cost[i] = shifted_sphere(nests[i]);
  const Eigen::VectorXd xbest = nests[first_argmin(cost)];
  const double sigma = mantegna_sigma_u(o.beta);
  Batch levy(n, Eigen::VectorXd::Zero(d));
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) {
      const double step = levy_step(rng, o.beta, sigma);
      const double z = rng.normal();
      const double diff = nests[i][j] - xbest[j];
      levy[i][j] = diff == 0.0 ? nests[i][j]
                               : std::clamp(nests[i][j] + o.alpha * step * diff * z, 0.0, 1.0);
    }
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(rec.batches[0][i], nests[i]);
    EXPECT_EQ(rec.batches[1][i], levy[i]) << "Lévy trial " << i;
    if (shifted_sphere(levy[i]) <= cost[i]) nests[i] = levy[i];
  }
  std::vector<std::vector<bool>> k(n, std::vector<bool>(static_cast<std::size_t>(d)));
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) k[i][static_cast<std::size_t>(j)] = rng.uniform() > o.pa;
  const double r = rng.uniform();
  auto perm = [&] {
    std::vector<std::size_t> p(n);
    std::iota(p.begin(), p.end(), std::size_t{0});
    for (std::size_t m = n - 1; m >= 1; --m) std::swap(p[m], p[rng.below(m + 1)]);
    return p;
  };
  const auto p1 = perm();
  const auto p2 = perm();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::VectorXd want = nests[i];
    for (int j = 0; j < d; ++j)
      if (k[i][static_cast<std::size_t>(j)])
        want[j] = std::clamp(nests[i][j] + r * (nests[p1[i]][j] - nests[p2[i]][j]), 0.0, 1.0);
    EXPECT_EQ(rec.batches[2][i], want) << "discovery trial " << i;
  }
}

// --- stopping ---------------------------------------------------------------------------

TEST(CuckooSearch, StopsBeforeABatchThatWouldExceedTheEvaluationBudget) {
  CuckooSearch cs({}, 2);
  StopCriteria s;
  s.max_evaluations = 100;  // 15 + 30 + 30 = 75, + 15 = 90; the next 15 would make 105
  Recorder rec{shifted_sphere, {}, {}};
  const OptimizerResult r = cs.minimize(rec.objective(), 2, std::nullopt, s, {});
  EXPECT_EQ(r.evaluations, 90);
  EXPECT_EQ(r.reason, StopReason::MaxEvaluations);
  EXPECT_EQ(r.generations, 2);
  s.max_evaluations = 14;
  EXPECT_THROW((void)cs.minimize(rec.objective(), 2, std::nullopt, s, {}), std::invalid_argument);
}

TEST(CuckooSearch, StopsAtTheTarget) {
  CuckooSearch cs({}, 2);
  StopCriteria s;
  s.max_evaluations = 100000;
  s.target_cost = 1e-3;
  Recorder rec{shifted_sphere, {}, {}};
  const OptimizerResult r = cs.minimize(rec.objective(), 2, std::nullopt, s, {});
  EXPECT_EQ(r.reason, StopReason::TargetReached);
  EXPECT_LE(r.best_cost, 1e-3);
  EXPECT_GT(r.history[r.history.size() - 2].best, 1e-3);  // it stopped at the first batch below
  EXPECT_LT(r.evaluations, 100000);
}

TEST(CuckooSearch, StopsOnStagnation) {
  CuckooSearch cs({}, 2);
  StopCriteria s;
  s.max_generations = 1000;
  s.stagnation_generations = 5;
  const OptimizerResult r =
      cs.minimize([](const Batch&, std::vector<double>& c) { std::fill(c.begin(), c.end(), 2.0); },
                  2, std::nullopt, s, {});
  EXPECT_EQ(r.reason, StopReason::Stagnation);
  EXPECT_EQ(r.generations, 6);  // the reference is set at generation 1
}

TEST(CuckooSearch, ShouldStopInterruptsBetweenBatchesAndOnBatchSeesEveryRecord) {
  CuckooSearch cs({}, 2);
  int batches = 0;
  RunHooks hooks;
  hooks.on_batch = [&](const BatchRecord& rec, const OptimizerResult& so_far) {
    ++batches;
    EXPECT_EQ(rec.evaluations, so_far.evaluations);
    EXPECT_EQ(so_far.history.size(), static_cast<std::size_t>(batches));
  };
  hooks.should_stop = [&] { return batches == 4; };
  Recorder rec{shifted_sphere, {}, {}};
  const OptimizerResult r = cs.minimize(rec.objective(), 2, std::nullopt, generations(100), hooks);
  EXPECT_EQ(r.reason, StopReason::Interrupted);
  EXPECT_EQ(r.evaluations, 60);
  EXPECT_EQ(batches, 4);
}

TEST(CuckooSearch, StopsOnTheWallClock) {
  CuckooSearch cs({}, 2);
  StopCriteria s;
  s.wall_seconds = 0.05;
  const OptimizerResult r = cs.minimize(
      [](const Batch& p, std::vector<double>& c) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        for (std::size_t i = 0; i < p.size(); ++i) c[i] = shifted_sphere(p[i]);
      },
      2, std::nullopt, s, {});
  EXPECT_EQ(r.reason, StopReason::WallClock);
  EXPECT_GE(r.elapsed_s, 0.05);
}

TEST(CuckooSearch, AThrowingObjectiveFailsTheRunCleanly) {
  CuckooSearch cs({}, 2);
  int calls = 0;
  const OptimizerResult r = cs.minimize(
      [&](const Batch& p, std::vector<double>& c) {
        if (++calls == 3) throw std::runtime_error("simulation exploded");
        for (std::size_t i = 0; i < p.size(); ++i) c[i] = shifted_sphere(p[i]);
      },
      2, std::nullopt, generations(10), {});
  EXPECT_EQ(r.reason, StopReason::Failed);
  EXPECT_EQ(r.message, "the objective threw after 30 evaluations: simulation exploded");
  EXPECT_EQ(r.evaluations, 30);
  EXPECT_EQ(r.best_unit.size(), 2);  // the best so far is kept
}

TEST(CuckooSearch, RejectsAStartPointOutsideTheCube) {
  CuckooSearch cs({}, 2);
  try {
    (void)cs.minimize(Recorder{shifted_sphere, {}, {}}.objective(), 2, Eigen::Vector2d(0.5, 1.5),
                      generations(1), {});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "minimize: x0[1] = 1.5: must be in the unit cube [0, 1]");
  }
}

// --- determinism ------------------------------------------------------------------------

void expect_same_run(const OptimizerResult& a, const OptimizerResult& b) { testing::expect_same_optimizer_run(a, b); }

TEST(CuckooSearch, SameSeedGivesABitIdenticalRunAndAnotherSeedAnotherRun) {
  const TestFunction f = make_test_function("rastrigin", 4);
  Recorder r1{f, {}, {}}, r2{f, {}, {}}, r3{f, {}, {}};
  CuckooSearch a({}, 123), b({}, 123), c({}, 124);
  const OptimizerResult ra = a.minimize(r1.objective(), 4, std::nullopt, generations(40), {});
  const OptimizerResult rb = b.minimize(r2.objective(), 4, std::nullopt, generations(40), {});
  const OptimizerResult rc = c.minimize(r3.objective(), 4, std::nullopt, generations(40), {});
  expect_same_run(ra, rb);
  EXPECT_EQ(r1.batches, r2.batches);
  EXPECT_NE(ra.best_unit, rc.best_unit);
  EXPECT_NE(r1.batches[0], r3.batches[0]);
}

TEST(CuckooSearch, ThreadCountDoesNotChangeTheResult) {
  const TestFunction f = make_test_function("ackley", 3);
  BatchEvaluator one([&](const Eigen::VectorXd& u) { return f(u); }, {1, 1e12});
  BatchEvaluator two([&](const Eigen::VectorXd& u) { return f(u); }, {2, 1e12});
  CuckooSearch cs({}, 99);
  const OptimizerResult a = cs.minimize(one.objective(), 3, std::nullopt, generations(30), {});
  const OptimizerResult b = cs.minimize(two.objective(), 3, std::nullopt, generations(30), {});
  expect_same_run(a, b);
}

// --- accuracy ---------------------------------------------------------------------------

double median_best(const std::string& name, int dim, long evals) {
  const TestFunction f = make_test_function(name, dim);
  std::vector<double> best;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    CuckooSearch cs({}, seed);
    StopCriteria s;
    s.max_evaluations = evals;
    best.push_back(cs.minimize(Recorder{f, {}, {}}.objective(), dim, std::nullopt, s, {}).best_cost);
  }
  std::sort(best.begin(), best.end());
  return best[2];
}

// Budgets and accuracies for the paper's settings (15 nests, pa 0.5, alpha 0.01), median over
// seeds 1..5; measured medians in the comments leave a margin of at least 7x.
TEST(CuckooSearch, ReachesStatedAccuraciesOnBenchmarkFunctions) {
  EXPECT_LT(median_best("sphere", 5, 6000), 1e-4);      // measured 2.2e-6
  EXPECT_LT(median_best("rosenbrock", 2, 6000), 0.02);  // measured 2.8e-3
  EXPECT_LT(median_best("ackley", 2, 6000), 0.01);      // measured 4.1e-4
}

// --- test functions ---------------------------------------------------------------------

TEST(TestFunctions, AreZeroAtTheirMinimiserAndPositiveElsewhere) {
  for (const auto& name : test_function_names()) {
    for (int dim : {2, 5}) {
      const TestFunction f = make_test_function(name, dim);
      EXPECT_NEAR(f.at(f.minimizer()), 0.0, 1e-12) << name;
      EXPECT_GT(f(Eigen::VectorXd::Constant(dim, 0.9)), 0.1) << name;
      Eigen::VectorXd shift = Eigen::VectorXd::Constant(dim, 0.7);
      const TestFunction g = make_test_function(name, dim, shift);
      EXPECT_NEAR(g.at(g.minimizer()), 0.0, 1e-12) << name;
    }
  }
}

TEST(TestFunctions, UseTheLiteratureDomainsAndValues) {
  const TestFunction s = make_test_function("sphere", 3);
  EXPECT_DOUBLE_EQ(s(Eigen::VectorXd::Ones(3)), 3 * 5.12 * 5.12);
  const TestFunction r = make_test_function("rosenbrock", 2);
  EXPECT_EQ(r.lower, -5.0);
  EXPECT_EQ(r.upper, 10.0);
  EXPECT_DOUBLE_EQ(r.at(Eigen::Vector2d(0.0, 0.0)), 1.0);
  const TestFunction ra = make_test_function("rastrigin", 2);
  EXPECT_NEAR(ra.at(Eigen::Vector2d(1.0, 0.0)), 1.0, 1e-12);
  EXPECT_EQ(make_test_function("ackley", 2).upper, 32.768);
  EXPECT_EQ(make_test_function("griewank", 2).lower, -600.0);
  try {
    (void)make_test_function("rosenbrock", 1);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "test function rosenbrock: dim = 1: must be at least 2");
  }
  EXPECT_THROW((void)make_test_function("foo", 2), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
