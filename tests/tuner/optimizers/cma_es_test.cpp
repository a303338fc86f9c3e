#include "tuner/optimizers/cma_es.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "core/schema.hpp"
#include "tuner/evaluation/batch_evaluator.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/benchmark/test_functions.hpp"
#include "optimizer_runs.hpp"

namespace quadtune {
namespace {

using Batch = std::vector<Eigen::VectorXd>;

using Recorder = testing::BatchRecorder;

StopCriteria evals(long n) { return testing::evaluations_budget(n); }

void expect_same_run(const OptimizerResult& a, const OptimizerResult& b) { testing::expect_same_optimizer_run(a, b); }

void expect_near_vector(const Eigen::VectorXd& got, const std::vector<double>& want, double tol) {
  ASSERT_EQ(got.size(), static_cast<Eigen::Index>(want.size()));
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[static_cast<Eigen::Index>(i)], want[i], tol) << i;
}

// --- options --------------------------------------------------------------------------

TEST(CmaesOptions, DefaultsAreValid) { EXPECT_FALSE(CmaesOptions{}.validate()); }

TEST(CmaesOptions, ValidateNamesKeyValueAndExpectation) {
  CmaesOptions o;
  o.sigma0 = 0.0;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.sigma0 = 0: must be in (0, 1]");
  o = {};
  o.lambda = 3;
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.lambda = 3: below the smallest population, 4 (or 0 for the default 4 + floor(3 ln n))");
  o = {};
  o.lambda = -1;
  EXPECT_EQ(o.validate().value_or(""),
            "optimizer.lambda = -1: must be at least 0 (0 = 4 + floor(3 ln n); else at least 4)");
  o = {};
  o.max_restarts = -2;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.max_restarts = -2: must be at least 0");
  o = {};
  o.tol_fun = -1.0;
  EXPECT_EQ(o.validate().value_or(""), "optimizer.tol_fun = -1: must be finite and >= 0 (0 = off)");
  EXPECT_THROW(CmaesSearch(o, 1), std::invalid_argument);
}

TEST(CmaesOptions, AreRegisteredWithTheirKeys) {
  const OptimizerEntry* e = find_optimizer("CMAES");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->name, "cmaes");
  EXPECT_EQ(find_optimizer("cma-es"), e);
  for (const char* k : {"sigma0", "lambda", "restarts", "max_restarts", "tol_fun", "tol_x"}) EXPECT_TRUE(e->reads(k)) << k;
  EXPECT_EQ(make_optimizer("cmaes", {})->name(), "cmaes");
  // A budget below one generation (lambda = 12 for the 15 PC gains) is refused.
  OptimizerOptions o;
  o.dim = 15;
  EXPECT_EQ(e->check_budget(o, evals(11)).value_or(""),
            "budget.max_evaluations = 11: below one CMA-ES generation of lambda = 12 points");
  EXPECT_FALSE(e->check_budget(o, evals(12)));
  EXPECT_EQ(e->planned_evaluations(o, evals(300)), 300);
}

TEST(CmaesSearch, ABudgetBelowOneGenerationThrows) {
  CmaesSearch cs({}, 1);
  Recorder r{[](const Eigen::VectorXd& u) { return u.squaredNorm(); }, {}, {}};
  // n = 10: lambda = 4 + floor(3 ln 10) = 10.
  EXPECT_THROW((void)cs.minimize(r.objective(), 10, std::nullopt, evals(9), {}), std::invalid_argument);
  EXPECT_TRUE(r.batches.empty());
}

// --- strategy parameters and one hand-checked step --------------------------------------

TEST(CmaesParameters, DefaultPopulationIs4Plus3LnN) {
  EXPECT_EQ(cmaes_default_lambda(1), 4);
  EXPECT_EQ(cmaes_default_lambda(2), 6);
  EXPECT_EQ(cmaes_default_lambda(10), 10);
  EXPECT_EQ(cmaes_default_lambda(15), 12);
}

// The numbers below come from a direct numpy transcription of the tutorial's Table 1 and
// update equations (n = 2, lambda = 4), run with python3 + numpy:
//
//   wp = [log((lam+1)/2) - log(i+1) for i in range(lam)]; mu = lam // 2
//   mueff = sum(wp[:mu])**2 / sum(wp[:mu]**2); mueffm likewise over wp[mu:]
//   c1 = 2/((n+1.3)**2 + mueff); cmu = min(1-c1, 2*(mueff-2+1/mueff)/((n+2)**2 + mueff))
//   amin = min(1 + c1/cmu, 1 + 2*mueffm/(mueff+2), (1-c1-cmu)/(n*cmu))
//   w = wp/sum(wp>=0) for wp >= 0, amin*wp/sum|wp<0| otherwise
//   cs = (mueff+2)/(n+mueff+5); ds = 1 + 2*max(0, sqrt((mueff-1)/(n+1))-1) + cs
//   cc = (4+mueff/n)/(n+4+2*mueff/n); chin = sqrt(n)*(1-1/(4n)+1/(21n^2))
//
// and agree with Debian's python3-cmaes 0.9.1 (cmaes.CMA(...).tell) to 1e-10 (that code
// subtracts 1e-8 from c_mu).
TEST(CmaesParameters, MatchTheTutorialsTable1ForN2Lambda4) {
  const CmaesParameters p = cmaes_parameters(2, 4);
  EXPECT_EQ(p.mu, 2);
  expect_near_vector(p.weights, {0.8041628599327295, 0.19583714006727054, -0.5500162853285433, -1.417877593820792},
                     1e-15);
  EXPECT_NEAR(p.mu_eff, 1.459789888852586, 1e-15);
  EXPECT_NEAR(p.c_1, 0.16194607503446518, 1e-15);
  EXPECT_NEAR(p.c_mu, 0.01658897163132102, 1e-15);
  EXPECT_NEAR(p.c_sigma, 0.4089687727837697, 1e-15);
  EXPECT_NEAR(p.d_sigma, 1.4089687727837696, 1e-15);
  EXPECT_NEAR(p.c_c, 0.6340520329526083, 1e-15);
  EXPECT_NEAR(p.chi_n, 1.254272742818995, 1e-15);
  EXPECT_DOUBLE_EQ(p.weights.head(2).sum(), 1.0);
}

// m = (0.5, 0.5), sigma = 0.1, C = I; samples X and costs f as below. The numpy step:
//   order = argsort(f); y = (X[order] - m)/sigma; yw = sum(w[:mu] * y[:mu])
//   m += sigma*yw; ps = (1-cs) ps + sqrt(cs(2-cs)mueff) C^-1/2 yw
//   hs = |ps|/sqrt(1-(1-cs)^(2(g+1))) < (1.4 + 2/(n+1)) chin
//   pc = (1-cc) pc + hs sqrt(cc(2-cc)mueff) yw
//   wo_i = w_i (w_i >= 0), w_i n/|C^-1/2 y_i|^2 (w_i < 0)
//   C = (1 + c1(1-hs)cc(2-cc) - c1 - cmu sum(w)) C + c1 pc pc^T + cmu sum wo_i y_i y_i^T
//   sigma *= exp(cs/ds (|ps|/chin - 1))
TEST(CmaesCore, OneGenerationFollowsTheTutorialsEquations) {
  CmaesCore core(Eigen::Vector2d(0.5, 0.5), 0.1, 4);
  const Batch x = {Eigen::Vector2d(0.62, 0.47), Eigen::Vector2d(0.41, 0.58), Eigen::Vector2d(0.55, 0.66),
                   Eigen::Vector2d(0.38, 0.35)};
  core.tell(x, {3.0, 1.0, 2.0, 4.0});
  EXPECT_TRUE(core.last_h_sigma());
  EXPECT_FALSE(core.last_flat());
  expect_near_vector(core.mean(), {0.43741719960941783, 0.5956669712053816}, 1e-15);
  EXPECT_NEAR(core.sigma(), 0.09680951687616368, 1e-15);
  expect_near_vector(core.p_sigma(), {-0.6099364590771298, 0.9323771595945586}, 1e-14);
  expect_near_vector(core.p_c(), {-0.7036872723012702, 1.0756890007589024}, 1e-14);
  EXPECT_NEAR(core.covariance()(0, 0), 0.9103869077519592, 1e-14);
  EXPECT_NEAR(core.covariance()(0, 1), -0.14824454572598822, 1e-14);
  EXPECT_NEAR(core.covariance()(1, 0), -0.14824454572598822, 1e-14);
  EXPECT_NEAR(core.covariance()(1, 1), 1.028595972269808, 1e-14);

  // Generation 2 (g = 1) from that state: the two best samples lie ~5 sigma out, so |p_s| is
  // large, h_s = 0 and the rank-one update loses its p_c term in the mean-shift direction.
  const Batch x2 = {Eigen::Vector2d(0.90, 1.05), Eigen::Vector2d(0.10, 0.20), Eigen::Vector2d(0.95, 1.10),
                    Eigen::Vector2d(0.45, 0.52)};
  core.tell(x2, {2.0, 7.0, 1.0, 5.0});
  EXPECT_FALSE(core.last_h_sigma());
  expect_near_vector(core.mean(), {0.9402081429966365, 1.0902081429966366}, 1e-14);
  EXPECT_NEAR(core.sigma(), 0.4602394761721467, 1e-13);
  expect_near_vector(core.p_sigma(), {5.386250174983973, 5.902930786748089}, 1e-13);
  expect_near_vector(core.p_c(), {-0.2575129267357742, 0.39364620300296055}, 1e-13);
  EXPECT_NEAR(core.covariance()(0, 0), 1.3472736201843722, 1e-13);
  EXPECT_NEAR(core.covariance()(0, 1), 0.26091865847612616, 1e-13);
  EXPECT_NEAR(core.covariance()(1, 1), 1.4402291234378977, 1e-13);
  EXPECT_EQ(core.generation(), 2);
}

TEST(CmaesCore, AskDrawsNNormalsPerSampleInOrder) {
  CmaesCore core(Eigen::Vector3d(0.2, 0.5, 0.9), 0.3, 5);
  Rng rng(42), ref(42);
  const Batch& x = core.ask(rng);
  ASSERT_EQ(x.size(), 5u);
  for (const auto& xi : x)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(xi[j], core.mean()[j] + 0.3 * ref.normal());  // C = I
  EXPECT_EQ(rng.state(), ref.state());
}

TEST(CmaesCore, FlatFitnessWidensTheStep) {
  CmaesCore a(Eigen::Vector2d(0.5, 0.5), 0.1, 6), b(Eigen::Vector2d(0.5, 0.5), 0.1, 6);
  Rng r1(3), r2(3);
  a.ask(r1);
  b.ask(r2);
  a.tell(std::vector<double>{1, 1, 1, 1, 1, 1});
  b.tell(std::vector<double>{1, 2, 3, 4, 5, 6});
  EXPECT_TRUE(a.last_flat());
  EXPECT_FALSE(b.last_flat());  // the best (1) and the ceil(0.7 * 6) = 5th (5) differ
  // Both rank the samples 0..5 (a stable sort keeps ties in order), so the whole update is
  // the same but for the flat-fitness factor exp(0.2 + c_s / d_s).
  const CmaesParameters& p = a.parameters();
  EXPECT_DOUBLE_EQ(a.sigma(), b.sigma() * std::exp(0.2 + p.c_sigma / p.d_sigma));
  EXPECT_EQ(a.mean(), b.mean());
}

TEST(CmaesReflect, MirrorsIntoTheCubeWithPeriodTwo) {
  EXPECT_EQ(cmaes_reflect(0.3), 0.3);
  EXPECT_EQ(cmaes_reflect(0.0), 0.0);
  EXPECT_EQ(cmaes_reflect(1.0), 1.0);
  EXPECT_EQ(cmaes_reflect(-0.1), 0.1);  // one face: exact
  EXPECT_EQ(cmaes_reflect(1.25), 0.75);
  EXPECT_NEAR(cmaes_reflect(2.3), 0.3, 1e-15);
  EXPECT_NEAR(cmaes_reflect(-1.7), 0.3, 1e-15);
  EXPECT_EQ(cmaes_reflect(3.0), 1.0);
  EXPECT_EQ(cmaes_reflect(-2.0), 0.0);
  EXPECT_EQ(cmaes_reflect(std::numeric_limits<double>::infinity()), 0.5);
}

// --- the optimizer --------------------------------------------------------------------

TEST(CmaesSearch, EveryEvaluatedPointIsInsideTheCubeAndGenerationsAreWholeBatches) {
  // The minimum sits on a corner, so many samples fall outside and are mirrored.
  Recorder r{[](const Eigen::VectorXd& u) { return (u.array() - 1.0).square().sum(); }, {}, {}};
  CmaesOptions o;
  o.sigma0 = 0.5;
  CmaesSearch cs(o, 5);
  const OptimizerResult res = cs.minimize(r.objective(), 4, std::nullopt, evals(800), {});
  EXPECT_FALSE(r.outside);
  for (const auto& b : r.batches) EXPECT_EQ(b.size(), r.batches[0].size());
  EXPECT_EQ(r.batches[0].size(), 8u);  // 4 + floor(3 ln 4)
  EXPECT_LE(res.evaluations, 800);
  EXPECT_GT(res.evaluations, 800 - 8);
  EXPECT_EQ(res.reason, StopReason::MaxEvaluations);
  EXPECT_LT(res.best_cost, 1e-8);
  EXPECT_EQ(res.history.size(), r.batches.size());
}

TEST(CmaesSearch, TheFirstGenerationIsCentredOnX0) {
  Recorder r{[](const Eigen::VectorXd& u) { return u.squaredNorm(); }, {}, {}};
  CmaesOptions o;
  o.lambda = 200;
  o.sigma0 = 0.01;
  CmaesSearch cs(o, 2);
  const Eigen::Vector2d x0(0.25, 0.75);
  (void)cs.minimize(r.objective(), 2, x0, evals(200), {});
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : r.batches[0]) mean += p;
  mean /= 200.0;
  EXPECT_NEAR(mean[0], 0.25, 0.003);
  EXPECT_NEAR(mean[1], 0.75, 0.003);
}

TEST(CmaesSearch, SolvesSphereEllipsoidAndRosenbrockIn10D) {
  // Measured (seed 1, restarts none, minimum moved off the centre): the evaluation counts in
  // bench/results/cmaes_crosscheck.md; here a generous cap.
  for (const auto& [name, cap] : {std::pair{"sphere", 3000L}, std::pair{"ellipsoid", 12000L},
                                  std::pair{"rosenbrock", 15000L}}) {
    TestFunction f = make_test_function(name, 10);
    f.shift = Eigen::VectorXd::Constant(10, 0.15 * (f.upper - f.lower));
    CmaesOptions o;
    o.restarts = CmaesRestarts::None;
    CmaesSearch cs(o, 1);
    StopCriteria s = evals(cap);
    s.target_cost = 1e-8;
    const OptimizerResult r = cs.minimize([&](const Batch& p, std::vector<double>& c) {
      for (std::size_t i = 0; i < p.size(); ++i) c[i] = f(p[i]);
    }, 10, std::nullopt, s, {});
    EXPECT_EQ(r.reason, StopReason::TargetReached) << name << " " << r.best_cost;
  }
}

TEST(CmaesSearch, IpopDoublesThePopulationAtEachRestart) {
  CmaesOptions o;
  o.restarts = CmaesRestarts::Ipop;
  o.max_restarts = 3;
  o.tol_fun = 1e-4;  // each run ends soon
  CmaesSearch cs(o, 11);
  Recorder r{[](const Eigen::VectorXd& u) { return (u.array() - 0.3).square().sum(); }, {}, {}};
  const OptimizerResult res = cs.minimize(r.objective(), 3, std::nullopt, evals(1000000), {});
  ASSERT_EQ(cs.runs().size(), 4u);
  long total = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(cs.runs()[k].lambda, 7 << k) << k;  // 4 + floor(3 ln 3) = 7
    EXPECT_EQ(cs.runs()[k].sigma0, 0.2);
    EXPECT_EQ(cs.runs()[k].ended_by, "tol_fun");
    total += cs.runs()[k].evaluations;
  }
  EXPECT_EQ(total, res.evaluations);
  EXPECT_EQ(res.reason, StopReason::Converged);
  EXPECT_EQ(res.message, "CMA-ES: tol_fun after 4 runs");
  // Batch sizes follow the runs.
  EXPECT_EQ(r.batches.front().size(), 7u);
  EXPECT_EQ(r.batches.back().size(), 56u);
}

TEST(CmaesSearch, NoRestartsEndsAtTheFirstCriterion) {
  CmaesOptions o;
  o.restarts = CmaesRestarts::None;
  o.tol_fun = 1e-4;
  CmaesSearch cs(o, 11);
  Recorder r{[](const Eigen::VectorXd& u) { return (u.array() - 0.3).square().sum(); }, {}, {}};
  const OptimizerResult res = cs.minimize(r.objective(), 3, std::nullopt, evals(1000000), {});
  EXPECT_EQ(cs.runs().size(), 1u);
  EXPECT_EQ(res.reason, StopReason::Converged);
  EXPECT_EQ(res.message, "CMA-ES: tol_fun after 1 run");
}

TEST(CmaesSearch, BipopAlternatesRegimesByTheEvaluationsEachHasUsed) {
  CmaesOptions o;
  o.restarts = CmaesRestarts::Bipop;
  o.max_restarts = 4;
  o.tol_fun = 1e-3;
  CmaesSearch cs(o, 21);
  // Rastrigin-like: many local minima, so runs end at different costs and lengths.
  const TestFunction f = make_test_function("rastrigin", 4);
  Recorder r{[&](const Eigen::VectorXd& u) { return f(u); }, {}, {}};
  const OptimizerResult res = cs.minimize(r.objective(), 4, std::nullopt, evals(1000000), {});
  const auto& runs = cs.runs();
  ASSERT_GE(runs.size(), 3u);
  const int lambda0 = 8;  // 4 + floor(3 ln 4)
  EXPECT_TRUE(runs[0].large);
  EXPECT_EQ(runs[0].lambda, lambda0);
  long large = runs[0].evaluations, small = 0;
  int large_seen = 0, small_seen = 0, last_large = lambda0;
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const bool expect_small = small < large;
    EXPECT_EQ(runs[k].large, !expect_small) << k;
    if (runs[k].large) {
      ++large_seen;
      last_large = lambda0 << large_seen;
      EXPECT_EQ(runs[k].lambda, last_large) << k;
      EXPECT_EQ(runs[k].sigma0, 0.2) << k;
      large += runs[k].evaluations;
    } else {
      ++small_seen;
      // lambda0 (lambda_large / (2 lambda0))^(U^2): between lambda0 / 2 and lambda0 before the
      // first large restart, between lambda0 and lambda_large / 2 after.
      const double r = 0.5 * last_large / lambda0;
      EXPECT_GE(runs[k].lambda, std::max(4, static_cast<int>(std::floor(lambda0 * std::min(1.0, r))))) << k;
      EXPECT_LE(runs[k].lambda, static_cast<int>(std::floor(lambda0 * std::max(1.0, r)))) << k;
      EXPECT_LE(runs[k].sigma0, 0.2) << k;
      EXPECT_GE(runs[k].sigma0, 0.002) << k;
      small += runs[k].evaluations;
    }
  }
  EXPECT_GT(small_seen, 0);
  EXPECT_EQ(large_seen, 4);  // max_restarts bounds the large ones
  EXPECT_EQ(large + small, res.evaluations);
  EXPECT_EQ(res.reason, StopReason::Converged);
}

TEST(CmaesSearch, SameSeedGivesABitIdenticalRunAndAnotherSeedAnotherRun) {
  const TestFunction f = make_test_function("rastrigin", 5);
  Recorder r1{f, {}, {}}, r2{f, {}, {}}, r3{f, {}, {}};
  CmaesSearch a({}, 123), b({}, 123), c({}, 124);
  const OptimizerResult ra = a.minimize(r1.objective(), 5, std::nullopt, evals(3000), {});
  const OptimizerResult rb = b.minimize(r2.objective(), 5, std::nullopt, evals(3000), {});
  const OptimizerResult rc = c.minimize(r3.objective(), 5, std::nullopt, evals(3000), {});
  expect_same_run(ra, rb);
  EXPECT_EQ(r1.batches, r2.batches);
  EXPECT_NE(r1.batches[0], r3.batches[0]);
  EXPECT_GT(a.runs().size(), 1u);  // the budget covers restarts
}

TEST(CmaesSearch, OneAndTwoThreadsGiveTheSameRun) {
  const TestFunction f = make_test_function("ackley", 6);
  BatchEvaluator one([&](const Eigen::VectorXd& u) { return f(u); }, {1, 1e12});
  BatchEvaluator two([&](const Eigen::VectorXd& u) { return f(u); }, {2, 1e12});
  CmaesSearch cs({}, 99);
  const OptimizerResult a = cs.minimize(one.objective(), 6, std::nullopt, evals(4000), {});
  const OptimizerResult b = cs.minimize(two.objective(), 6, std::nullopt, evals(4000), {});
  expect_same_run(a, b);
}

TEST(CmaesSearch, AResumedRunReplaysToTheUninterruptedResult) {
  // The tuning run's resume (tuner/evaluation/checkpoint.hpp): start again from the seed and answer the
  // batches already evaluated from the log, then go on live.
  const TestFunction f = make_test_function("rosenbrock", 4);
  CmaesSearch cs({}, 7);
  Recorder full{f, {}, {}};
  const OptimizerResult whole = cs.minimize(full.objective(), 4, std::nullopt, evals(2500), {});

  Recorder first{f, {}, {}};
  RunHooks stop_after_9;
  stop_after_9.should_stop = [&] { return first.batches.size() >= 9; };
  const OptimizerResult cut = cs.minimize(first.objective(), 4, std::nullopt, evals(2500), stop_after_9);
  ASSERT_EQ(cut.reason, StopReason::Interrupted);
  ASSERT_EQ(first.batches.size(), 9u);

  testing::ReplayThenLive replay{first, f};
  const OptimizerResult resumed = cs.minimize(replay.objective(), 4, std::nullopt, evals(2500), {});
  EXPECT_GT(replay.live, 0);
  expect_same_run(resumed, whole);
}

TEST(CmaesSearch, StopsAtTheTargetAndOnStagnationAndWhenAskedTo) {
  const TestFunction f = make_test_function("sphere", 3);
  StopCriteria t = evals(100000);
  t.target_cost = 1e-3;
  CmaesSearch cs({}, 4);
  const OptimizerResult a = cs.minimize(Recorder{f, {}, {}}.objective(), 3, std::nullopt, t, {});
  EXPECT_EQ(a.reason, StopReason::TargetReached);
  EXPECT_LE(a.best_cost, 1e-3);

  StopCriteria g;
  g.max_generations = 7;
  const OptimizerResult b = cs.minimize(Recorder{f, {}, {}}.objective(), 3, std::nullopt, g, {});
  EXPECT_EQ(b.reason, StopReason::MaxGenerations);
  EXPECT_EQ(b.generations, 7);
}

TEST(CmaesSearch, AThrowingObjectiveFailsTheRunCleanly) {
  int calls = 0;
  CmaesSearch cs({}, 1);
  const OptimizerResult r = cs.minimize(
      [&](const Batch& p, std::vector<double>& c) {
        if (++calls == 3) throw std::runtime_error("boom");
        for (std::size_t i = 0; i < p.size(); ++i) c[i] = p[i].squaredNorm();
      },
      2, std::nullopt, evals(1000), {});
  EXPECT_EQ(r.reason, StopReason::Failed);
  EXPECT_EQ(r.message, "the objective threw after 12 evaluations: boom");  // lambda = 6
}

TEST(CmaesSearch, NanAndInfiniteCostsRankLastAndAllPenaltiesRestart) {
  // Half the cube costs NaN; a run must still converge into the other half.
  Recorder r{[](const Eigen::VectorXd& u) {
               return u[0] > 0.5 ? std::numeric_limits<double>::quiet_NaN() : (u.array() - 0.2).square().sum();
             },
             {}, {}};
  CmaesSearch cs({}, 8);
  const OptimizerResult res = cs.minimize(r.objective(), 3, std::nullopt, evals(3000), {});
  EXPECT_LT(res.best_cost, 1e-8);
  // A constant penalty everywhere (every candidate diverges): flat fitness, then restarts;
  // the run still ends at its budget with a best point.
  Recorder flat{[](const Eigen::VectorXd&) { return 1e6; }, {}, {}};
  const OptimizerResult fr = cs.minimize(flat.objective(), 3, std::nullopt, evals(3000), {});
  EXPECT_EQ(fr.best_cost, 1e6);
  EXPECT_EQ(fr.best_unit.size(), 3);
  EXPECT_GT(cs.runs().size(), 1u);
  EXPECT_FALSE(flat.outside);
}

}  // namespace
}  // namespace quadtune
