#include "tuner/optimizers/nlopt_optimizer.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlopt.hpp>

#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/benchmark/test_functions.hpp"

namespace quadtune {
namespace {

using Batch = std::vector<Eigen::VectorXd>;

/// Sphere D = 3 on [-5.12, 5.12]^3 with its minimum moved off the centre (DIRECT samples the
/// centre first), counting calls and checking each is a batch of one inside the cube.
struct CountingSphere {
  TestFunction f = make_test_function("sphere", 3, Eigen::Vector3d(1.0, -2.0, 0.5));
  long calls = 0;
  bool outside = false;
  bool wrong_batch = false;

  BatchObjective objective() {
    return [this](const Batch& p, std::vector<double>& c) {
      ++calls;
      wrong_batch = wrong_batch || p.size() != 1;
      outside = outside || (p[0].array() < 0.0).any() || (p[0].array() > 1.0).any();
      c[0] = f(p[0]);
    };
  }
};

StopCriteria evals(long n) {
  StopCriteria s;
  s.max_evaluations = n;
  return s;
}

TEST(NloptOptions, DefaultsAreValid) { EXPECT_FALSE(NloptOptions{}.validate()); }

TEST(NloptOptions, ValidateGivesTheFieldValueAndRange) {
  NloptOptions o;
  o.local_algorithm = "GN_ESCH";
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.local_algorithm = GN_ESCH: expected one of LN_SBPLX, LN_NELDERMEAD, LN_BOBYQA, "
            "LN_COBYLA, LN_PRAXIS, LN_NEWUOA_BOUND");
  o = {};
  o.population = -1;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.population = -1: must be at least 0 (0 = NLopt's default)");
  o = {};
  o.xtol_rel = -1e-3;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.xtol_rel = -0.001: must be finite and >= 0 (0 = off)");
  o = {};
  o.record_every = 0;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.record_every = 0: must be at least 1");
}

// NLopt algorithms named in the table of docs/optimizers.md#optimizers.
TEST(NloptOptimizer, OffersTheDocumentedAlgorithms) {
  const auto& names = nlopt_algorithm_names();
  for (const char* need : {"GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_ESCH", "GN_MLSL_LDS",
                           "LN_SBPLX", "LN_NELDERMEAD", "LN_BOBYQA", "LN_COBYLA"})
    EXPECT_NE(std::find(names.begin(), names.end(), need), names.end()) << need;
}

TEST(NloptOptimizer, EveryAlgorithmImprovesOnItsStartPointWithinTheBudget) {
  const Eigen::VectorXd centre = Eigen::VectorXd::Constant(3, 0.5);
  for (const auto& name : nlopt_algorithm_names()) {
    CountingSphere sphere;
    const double start = sphere.f(centre);
    NloptOptimizer opt(name, {}, 7);
    const OptimizerResult r = opt.minimize(sphere.objective(), 3, centre, evals(300), {});
    EXPECT_NE(r.reason, StopReason::Failed) << name << ": " << r.message;
    EXPECT_LT(r.best_cost, 0.5 * start) << name;
    EXPECT_LE(sphere.calls, 300) << name;
    EXPECT_EQ(sphere.calls, r.evaluations) << name;
    EXPECT_FALSE(sphere.outside) << name;
    EXPECT_FALSE(sphere.wrong_batch) << name;
    EXPECT_EQ(r.best_cost, sphere.f(r.best_unit)) << name;
  }
}

TEST(NloptOptimizer, LocalMethodsStartFromX0) {
  CountingSphere sphere;
  Eigen::VectorXd first;
  const Eigen::VectorXd x0 = Eigen::Vector3d(0.2, 0.9, 0.4);
  NloptOptimizer opt("LN_SBPLX", {}, 1);
  (void)opt.minimize(
      [&](const Batch& p, std::vector<double>& c) {
        if (first.size() == 0) first = p[0];
        c[0] = sphere.f(p[0]);
      },
      3, x0, evals(20), {});
  EXPECT_EQ(first, x0);
}

TEST(NloptOptimizer, AThrowingObjectiveStopsCleanlyAsFailed) {
  int calls = 0;
  for (const char* name : {"LN_BOBYQA", "GN_MLSL_LDS", "GN_DIRECT_L"}) {
    calls = 0;
    NloptOptimizer opt(name, {}, 1);
    const OptimizerResult r = opt.minimize(
        [&](const Batch& p, std::vector<double>& c) {
          if (++calls == 6) throw std::runtime_error("boom");
          c[0] = p[0].squaredNorm();
        },
        3, std::nullopt, evals(100), {});
    EXPECT_EQ(r.reason, StopReason::Failed) << name;
    EXPECT_EQ(r.message, "the objective threw after 5 evaluations: boom") << name;
    EXPECT_EQ(r.evaluations, 5) << name;
    EXPECT_EQ(calls, 6) << name;  // no call after the failure
  }
}

TEST(NloptOptimizer, HistoryHasOneRecordPerFifteenEvaluations) {
  CountingSphere sphere;
  NloptOptimizer opt("GN_CRS2_LM", {}, 3);
  int hooked = 0;
  RunHooks hooks;
  hooks.on_batch = [&](const BatchRecord&, const OptimizerResult&) { ++hooked; };
  const OptimizerResult r = opt.minimize(sphere.objective(), 3, std::nullopt, evals(100), hooks);
  ASSERT_EQ(r.history.size(), 7u);  // 6 full groups + the last 10
  EXPECT_EQ(hooked, 7);
  EXPECT_EQ(r.history[0].evaluations, 15);
  EXPECT_EQ(r.history.back().evaluations, 100);
  EXPECT_EQ(r.history.back().best, r.best_cost);
  EXPECT_EQ(r.generations, 6);
  EXPECT_EQ(r.reason, StopReason::MaxEvaluations);
}

TEST(NloptOptimizer, OurStoppingRulesForceAStopFromTheCallback) {
  {
    CountingSphere sphere;
    StopCriteria s = evals(5000);
    s.target_cost = 1e-2;
    const OptimizerResult r = NloptOptimizer("LN_NELDERMEAD", {}, 1)
                                  .minimize(sphere.objective(), 3, std::nullopt, s, {});
    EXPECT_EQ(r.reason, StopReason::TargetReached);
    EXPECT_LE(r.best_cost, 1e-2);
    EXPECT_EQ(sphere.calls, r.evaluations);
  }
  {
    CountingSphere sphere;
    StopCriteria s;
    s.max_generations = 4;
    const OptimizerResult r = NloptOptimizer("GN_ISRES", {}, 1)
                                  .minimize(sphere.objective(), 3, std::nullopt, s, {});
    EXPECT_EQ(r.reason, StopReason::MaxGenerations);
    EXPECT_EQ(r.evaluations, 60);
  }
  {
    CountingSphere sphere;
    RunHooks hooks;
    hooks.should_stop = [&] { return sphere.calls >= 33; };
    const OptimizerResult r = NloptOptimizer("GN_DIRECT_L", {}, 1)
                                  .minimize(sphere.objective(), 3, std::nullopt, evals(1000), hooks);
    EXPECT_EQ(r.reason, StopReason::Interrupted);
    EXPECT_EQ(sphere.calls, 33);
  }
}

TEST(NloptOptimizer, SameSeedGivesTheSameRunAndAnotherSeedAnother) {
  // GN_MLSL_LDS samples a Sobol sequence and its local method is deterministic: it uses no
  // random numbers at all, so only equality is checked for it.
  for (const std::string name : {"GN_ESCH", "GN_CRS2_LM", "GN_ISRES", "GN_MLSL_LDS"}) {
    CountingSphere a, b, c;
    const OptimizerResult ra = NloptOptimizer(name, {}, 5).minimize(a.objective(), 3, std::nullopt, evals(200), {});
    const OptimizerResult rb = NloptOptimizer(name, {}, 5).minimize(b.objective(), 3, std::nullopt, evals(200), {});
    const OptimizerResult rc = NloptOptimizer(name, {}, 6).minimize(c.objective(), 3, std::nullopt, evals(200), {});
    EXPECT_EQ(ra.best_unit, rb.best_unit) << name;
    ASSERT_EQ(ra.history.size(), rb.history.size()) << name;
    for (std::size_t i = 0; i < ra.history.size(); ++i) {
      EXPECT_EQ(ra.history[i].best, rb.history[i].best) << name;
      EXPECT_EQ(ra.history[i].median, rb.history[i].median) << name;
    }
    if (name != "GN_MLSL_LDS") {
      EXPECT_NE(ra.best_unit, rc.best_unit) << name;
    }
  }
}

TEST(OptimizerFactory, ChoosesByCaseInsensitiveName) {
  OptimizerOptions o;
  EXPECT_FALSE(o.validate());
  EXPECT_EQ(make_optimizer("CSA", o)->name(), "csa");
  EXPECT_EQ(make_optimizer("cuckoo", o)->name(), "csa");
  EXPECT_EQ(make_optimizer("ln_sbplx", o)->name(), "LN_SBPLX");
  EXPECT_EQ(make_optimizer("GN_DIRECT_L", o)->name(), "GN_DIRECT_L");
}

TEST(OptimizerFactory, UnknownNameListsTheValidOnes) {
  try {
    (void)make_optimizer("GN_AGS", {});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "algorithm = GN_AGS: expected one of auto, csa, cuckoo, cmaes, cma-es, nsga2, nsga-ii, GN_DIRECT, GN_DIRECT_L, "
                 "GN_DIRECT_L_RAND, GN_CRS2_LM, GN_ISRES, GN_ESCH, GN_MLSL_LDS, LN_SBPLX, "
                 "LN_NELDERMEAD, LN_BOBYQA, LN_COBYLA, LN_PRAXIS, LN_NEWUOA_BOUND");
  }
  OptimizerOptions bad;
  bad.cuckoo.nests = 3;
  try {
    (void)make_optimizer("csa", bad);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "optimizer.nests = 3: must be at least 5");
  }
}


// --- safety: best point, evaluation cap, wall clock, no hang ------------------------------

/// A sphere around 0.7 in 3-D whose every fifth call costs `penalty` (a failed simulation).
/// It provokes NLopt (2.7.1, Debian bookworm) on its own: LN_PRAXIS with maxeval 300 and
/// nlopt::srand(32) makes 317 evaluations and returns a point worse than the best it
/// evaluated; LN_NEWUOA_BOUND given HUGE_VAL every fifth call loops forever without calling
/// back (so that case is not run raw here).
struct SporadicPenalty {
  double penalty;
  long calls = 0;
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x;

  double at(const double* x) {
    ++calls;
    double v = 0.0;
    for (int i = 0; i < 3; ++i) v += (x[i] - 0.7) * (x[i] - 0.7);
    if (calls % 5 == 0) v = penalty;
    if (v < best) {
      best = v;
      best_x = Eigen::Map<const Eigen::Vector3d>(x);
    }
    return v;
  }
  BatchObjective objective() {
    return [this](const Batch& p, std::vector<double>& c) { c[0] = at(p[0].data()); };
  }
};

double sporadic_trampoline(unsigned, const double* x, double*, void* d) {
  return static_cast<SporadicPenalty*>(d)->at(x);
}

TEST(NloptSafety, TheFunctionProvokesNloptItself) {
  SporadicPenalty f{1e30};
  nlopt::opt o(nlopt::LN_PRAXIS, 3);
  o.set_lower_bounds(std::vector<double>(3, 0.0));
  o.set_upper_bounds(std::vector<double>(3, 1.0));
  o.set_min_objective(sporadic_trampoline, &f);
  o.set_maxeval(300);
  nlopt::srand(32);
  std::vector<double> x(3, 0.5);
  double fx = 0.0;
  (void)o.optimize(x, fx);
  EXPECT_GT(f.calls, 300);   // maxeval overrun
  EXPECT_GT(fx, f.best);     // NLopt's answer is not the best point it evaluated
}

TEST(NloptSafety, TheWrapperReturnsTheBestPointEverEvaluatedAndHonoursTheCap) {
  for (const auto& name : nlopt_local_algorithm_names()) {
    for (const double penalty : {1e30, std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::quiet_NaN()}) {
      SporadicPenalty f{penalty};
      const OptimizerResult r =
          NloptOptimizer(name, {}, 32).minimize(f.objective(), 3, Eigen::Vector3d(0.5, 0.5, 0.5), evals(300), {});
      EXPECT_NE(r.reason, StopReason::Failed) << name << ": " << r.message;
      EXPECT_LE(f.calls, 300) << name;
      EXPECT_EQ(r.evaluations, f.calls) << name;
      EXPECT_EQ(r.best_cost, f.best) << name << " penalty " << penalty;
      EXPECT_EQ(r.best_unit, f.best_x) << name;
    }
  }
  // LN_PRAXIS runs to the cap here: exactly 300 evaluations.
  SporadicPenalty f{1e30};
  const OptimizerResult r =
      NloptOptimizer("LN_PRAXIS", {}, 32).minimize(f.objective(), 3, Eigen::Vector3d(0.5, 0.5, 0.5), evals(300), {});
  EXPECT_EQ(f.calls, 300);
  EXPECT_EQ(r.reason, StopReason::MaxEvaluations);
}

TEST(NloptSafety, TheWallClockStopsEveryLocalMethodPromptly) {
  for (const auto& name : nlopt_local_algorithm_names()) {
    SporadicPenalty f{std::numeric_limits<double>::infinity()};
    StopCriteria s;
    s.wall_seconds = 0.05;
    const auto t0 = std::chrono::steady_clock::now();
    const OptimizerResult r = NloptOptimizer(name, {}, 1).minimize(
        [&](const Batch& p, std::vector<double>& c) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          c[0] = f.at(p[0].data());
        },
        3, Eigen::Vector3d(0.5, 0.5, 0.5), s, {});
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Either our rule or NLopt's own convergence ends it; never later than one evaluation
    // past the limit (plus scheduling slack on a loaded machine).
    EXPECT_TRUE(r.reason == StopReason::WallClock || r.reason == StopReason::Converged) << name << " " << r.message;
    EXPECT_LT(took, 1.0) << name;
    EXPECT_EQ(r.best_cost, f.best) << name;
  }
}

}  // namespace
}  // namespace quadtune
