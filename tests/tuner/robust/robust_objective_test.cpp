// Robust tuning: an uncertainty set is drawn once from its own seed and every candidate is
// scored on the same draws; the aggregate and the crash rule on hand-made outcomes; Theorem 1
// as a constraint; bad [uncertainty], [objective] and [constraints] input.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/theorem1.hpp"
#include "job_builder.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace quadtune {
namespace {

// Bad input for the error tests: a PC job on the perturbed plant, then `extra`.
std::string job(const std::string& extra, const std::string& kind = "pc") {
  return "seed = 5\n[controller]\nkind = \"" + kind + "\"\n[task]\nkind = \"p2p\"\ntraj = \"T\"\n"
         "[budget]\nmax_evaluations = 100\n[[scenarios]]\nplant = \"perturbed\"\n" + extra;
}

// PC on p2p-T, the perturbed plant crossed with six draws of its mass, inertia, thrust
// coefficient and a wind.
testing::JobBuilder robust_set() {
  return testing::JobBuilder()
      .seed(5)
      .task("p2p")
      .traj("T")
      .max_evaluations(100)
      .scenario("perturbed")
      .uncertainty(6, 11)
      .uniform("m", 0.25)
      .normal("Ixx", 0.05)
      .uniform_range("wind_x", -1, 1)
      .list("b", {0.9, 1.1}, true);
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_job_text(text, "r.toml", ".");
  } catch (const JobError& e) {
    return e.what();
  }
  return "";
}

TEST(UncertaintySet, EveryScenarioIsCrossedWithTheDrawsAndTheDrawsAreFixedByTheSetsSeed) {
  const JobSpec a = robust_set().spec("r.toml");
  ASSERT_EQ(a.uncertainty.samples, 6u);
  const CaseSet ca = CaseSet::for_tuning(a);
  ASSERT_EQ(ca.size(), 6u);
  // Another optimizer seed faces the very same draws (common random numbers).
  const CaseSet cb = CaseSet::for_tuning(robust_set().seed(9).spec("r.toml"));
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(ca.cases()[i].sample.truth.m, cb.cases()[i].sample.truth.m);
    EXPECT_EQ(ca.cases()[i].sample.wind_I, cb.cases()[i].sample.wind_I);
    EXPECT_EQ(ca.cases()[i].sample.noise_seed, cb.cases()[i].sample.noise_seed);
  }
  // The draws differ from one another, lie in their supports, and each has its noise stream.
  const double m0 = QuadParams{}.m;
  for (size_t i = 0; i < 6; ++i) {
    const PlantSample& s = ca.cases()[i].sample;
    EXPECT_GE(s.truth.m, 0.75 * m0);
    EXPECT_LE(s.truth.m, 1.25 * m0);
    EXPECT_GE(s.wind_I[0], -1.0);
    EXPECT_LE(s.wind_I[0], 1.0);
    EXPECT_TRUE(s.truth.b == 0.9 * QuadParams{}.b || s.truth.b == 1.1 * QuadParams{}.b);
    for (size_t k = 0; k < i; ++k) {
      EXPECT_NE(s.truth.m, ca.cases()[k].sample.truth.m);
      EXPECT_NE(s.noise_seed, ca.cases()[k].sample.noise_seed);
    }
  }
  // Another set seed, other draws.
  const CaseSet cc = CaseSet::for_tuning(robust_set().uncertainty(6, 12).spec("r.toml"));
  EXPECT_NE(ca.cases()[0].sample.truth.m, cc.cases()[0].sample.truth.m);
}

TEST(UncertaintySet, ValidationDrawsAreHeldOutFromTheTuningDraws) {
  const JobSpec j = robust_set().spec("r.toml");
  const CaseSet tuning = CaseSet::for_tuning(j);
  const CaseSet held = CaseSet::for_validation(j, 50, j.uncertainty.seed + 1);
  ASSERT_EQ(held.size(), 50u);
  for (const ScenarioCase& t : tuning.cases())
    for (const ScenarioCase& v : held.cases()) EXPECT_NE(t.sample.truth.m, v.sample.truth.m);
}

TEST(UncertaintySet, WithoutASetValidationUsesThePapersPerturbationWithFreshNoise) {
  const JobSpec j = testing::JobBuilder().controller("wc").max_evaluations(100).spec("r.toml");
  const CaseSet held = CaseSet::for_validation(j, 4, 99);
  ASSERT_EQ(held.size(), 4u);
  EXPECT_TRUE(held.setup(0).terms.noise);
  EXPECT_DOUBLE_EQ(held.cases()[0].sample.truth.m, 1.2 * QuadParams{}.m);
  EXPECT_NE(held.cases()[0].sample.noise_seed, held.cases()[1].sample.noise_seed);
}

RunOutcome ok(double c) {
  RunOutcome o;
  o.cost = c;
  o.simulated = true;
  return o;
}

TEST(RobustObjective, EachAggregateOnHandMadeOutcomes) {
  const std::vector<RunOutcome> row{ok(1), ok(2), ok(3), ok(4), ok(10), ok(4)};
  auto with = [&](std::function<void(AggregateOptions&)> objective) {
    const JobSpec j = robust_set().objective(std::move(objective)).spec("r.toml");
    TuningObjective o(j, 1);
    return o.combine(row);
  };
  EXPECT_DOUBLE_EQ(with([](AggregateOptions&) {}), 4.0);
  EXPECT_DOUBLE_EQ(with([](AggregateOptions& a) { a.kind = AggregateKind::Worst; }), 10.0);
  // CVaR at 2/3: the mean of the worst third of six equally weighted cases, {10, 4}.
  EXPECT_DOUBLE_EQ(with([](AggregateOptions& a) {
                     a.kind = AggregateKind::CVaR;
                     a.alpha = 0.6666666666666667;
                   }),
                   7.0);
  // mean + 2 std: the squared deviations from 4 sum to 50, the population std is sqrt(50 / 6).
  EXPECT_DOUBLE_EQ(with([](AggregateOptions& a) {
                     a.kind = AggregateKind::MeanPlusStd;
                     a.kappa = 2;
                   }),
                   4.0 + 2 * std::sqrt(50.0 / 6.0));
}

TEST(RobustObjective, ACandidateThatDivergesInAnyCaseCostsItsLargestPenalty) {
  const JobSpec j = robust_set().spec("r.toml");
  TuningObjective o(j, 1);
  std::vector<RunOutcome> row{ok(1), ok(2), ok(3), ok(4), ok(5), ok(6)};
  row[2].cost = 1.5e6;
  row[2].diverged = true;
  row[4].cost = 1.2e6;
  row[4].diverged = true;
  EXPECT_EQ(o.combine(row), 1.5e6);
}

TEST(RobustObjective, ARunBeyondALimitCostsAPenaltyAboveEveryRunWithinIt) {
  const JobSpec j = robust_set().constraints([](ConstraintOptions& c) { c.max_peak_current = 2; }).spec("r.toml");
  TuningObjective o(j, 1);
  std::vector<RunOutcome> row{ok(1), ok(2), ok(3), ok(4), ok(5), ok(6)};
  for (auto& r : row) r.peak_current = 1.9;
  const double within = o.combine(row);
  row[1].peak_current = 3.0;  // 50 % over
  const double beyond = o.combine(row);
  EXPECT_LT(within, 10.0);
  EXPECT_EQ(beyond, run_limit_penalty(DivergenceOptions{}, 0.5));
  EXPECT_GT(beyond, DivergenceOptions{}.penalty);
}

TEST(Theorem1Constraint, AViolatingCandidateIsRuledOutAboveEveryFeasibleOne) {
  const JobSpec j = robust_set().constraints([](ConstraintOptions& c) { c.theorem1 = true; }).spec("r.toml");
  TuningObjective o(j, 1);
  PcGains good;  // the paper's gains meet (41)-(43)
  EXPECT_EQ(o.theorem1_violation_of(good), 0.0);
  PcGains bad = good;
  bad.k = Vec3::Constant(1e-4);  // (43): min K > e3 / (4 min Lambda) fails
  const double v = o.theorem1_violation_of(bad);
  EXPECT_GT(v, 0.0);
  PcGains worse = bad;
  worse.k = Vec3::Constant(1e-6);
  EXPECT_GT(o.theorem1_violation_of(worse), v);  // the penalty leads back

  // Through the search space: a point whose gains violate it gets a fixed cost, not a run.
  Eigen::VectorXd params = j.space.to_params(Eigen::VectorXd::Constant(j.space.dim(), 0.5));
  const std::vector<std::string> names = j.space.names;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].rfind("k_", 0) == 0) params[static_cast<Eigen::Index>(i)] = j.space.lower[static_cast<Eigen::Index>(i)];
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i].rfind("lambda", 0) == 0) params[static_cast<Eigen::Index>(i)] = j.space.lower[static_cast<Eigen::Index>(i)];
  const Candidate c = o.candidate_at(params);
  ASSERT_TRUE(c.controller.has_value());
  const double vc = o.theorem1_violation_of(std::get<PcController>(*c.controller).gains());
  if (vc > 0.0) {
    ASSERT_TRUE(c.fixed_cost.has_value());
    EXPECT_GT(*c.fixed_cost, failure_penalty(DivergenceOptions{}));
  }
}

TEST(Theorem1Constraint, IsCheckedAtEveryDrawnMass) {
  // Gains that meet (41)-(42) at the nominal mass but not at a 25 % heavier one would be
  // accepted by a nominal-only check; the robust check sees the heavier draws.
  PcGains g;
  const double m0 = QuadParams{}.m;
  const Theorem1Options opt;
  // Lower Kp until (41) fails at 1.25 m0 but still holds at m0.
  double lo = 0.0, hi = 20.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    g.kp = Vec3::Constant(mid);
    const double masses_hi[] = {1.25 * m0};
    (theorem1_violation(g, masses_hi, opt) > 0.0 ? lo : hi) = mid;
  }
  g.kp = Vec3::Constant(0.5 * (lo + hi) - 1e-6);
  const double only_nominal[] = {m0};
  const double with_heavy[] = {m0, 1.25 * m0};
  if (theorem1_violation(g, only_nominal, opt) == 0.0) {
    EXPECT_GT(theorem1_violation(g, with_heavy, opt), 0.0);
  } else {
    GTEST_SKIP() << "the paper's other gains already fail (41) at the nominal mass at this Kp";
  }
}

TEST(Theorem1Constraint, IsCheckedAtTheEndsOfTheMassRangeTheSetCanDraw) {
  // A held-out draw (validation) may be heavier than every tuning draw: gains that fail (41)
  // only just below 1.25 m0, the top of the set's range, meet it at the nominal mass and at
  // the one drawn mass, and are still ruled out.
  const JobSpec j = testing::JobBuilder()
                         .seed(5)
                         .task("p2p")
                         .traj("T")
                         .max_evaluations(100)
                         .scenario("perturbed")
                         .uncertainty(1, 3)
                         .uniform("m", 0.25)
                         .constraints([](ConstraintOptions& c) { c.theorem1 = true; })
                         .spec("r.toml");
  const TuningObjective o(j, 1);
  const double m0 = QuadParams{}.m;
  const double drawn = o.cases().front().sample.truth.m;
  ASSERT_LT(drawn, 1.25 * m0 * (1.0 - 1e-6));
  const Theorem1Options opt;
  PcGains g;
  double lo = 0.0, hi = 20.0;  // the smallest Kp that meets (41) at 1.25 m0
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    g.kp = Vec3::Constant(mid);
    const double top[] = {1.25 * m0};
    (theorem1_violation(g, top, opt) > 0.0 ? lo : hi) = mid;
  }
  g.kp = Vec3::Constant(0.5 * (lo + hi) - 1e-9);
  const double seen[] = {m0, drawn};
  if (theorem1_violation(g, seen, opt) > 0.0)
    GTEST_SKIP() << "the paper's other gains already fail (41) at the nominal or drawn mass at this Kp";
  EXPECT_GT(o.theorem1_violation_of(g), 0.0);
  g.kp = Vec3::Constant(hi);
  EXPECT_EQ(o.theorem1_violation_of(g), 0.0);
}

TEST(RobustJobErrors, NameTheKeyTheValueAndWhatWasExpected) {
  EXPECT_NE(error_of(job("[uncertainty]\nsamples = 0\n")).find("uncertainty.samples"), std::string::npos);
  EXPECT_NE(error_of(job("[uncertainty]\nsamples = 4\nm = { dist = \"beta\", rel = 0.1 }\n")).find("uncertainty.m.dist"),
            std::string::npos);
  EXPECT_NE(error_of(job("[uncertainty]\nsamples = 4\nmass = { dist = \"uniform\", rel = 0.1 }\n")).find("unknown key"),
            std::string::npos);
  // A mass range reaching zero or below.
  const std::string neg = error_of(job("[uncertainty]\nsamples = 4\nm = { dist = \"uniform\", range = [-0.1, 0.3] }\n"));
  EXPECT_NE(neg.find("uncertainty.m"), std::string::npos) << neg;
  EXPECT_NE(error_of(job("[uncertainty]\nsamples = 4\nwind_x = { dist = \"uniform\", rel = 0.1 }\n")).find("range"),
            std::string::npos);
  const std::string cvar = error_of(job("[objective]\naggregate = \"cvar\"\ncvar_level = 1.5\n"));
  EXPECT_NE(cvar.find("objective.cvar_level = 1.5"), std::string::npos) << cvar;
  EXPECT_NE(error_of(job("[objective]\naggregate = \"mean\"\ncvar_level = 0.5\n")).find("objective.cvar_level"),
            std::string::npos);
  const std::string t1 = error_of(job("[constraints]\ntheorem1 = true\n", "wc"));
  EXPECT_NE(t1.find("constraints.theorem1"), std::string::npos) << t1;
  EXPECT_NE(t1.find("PC"), std::string::npos) << t1;
  const std::string wind = error_of(
      "[controller]\nkind = \"pc\"\n[budget]\nmax_evaluations = 100\n[[scenarios]]\nplant = \"nominal\"\n"
      "[uncertainty]\nsamples = 2\nwind_x = { dist = \"uniform\", range = [-1, 1] }\n");
  EXPECT_NE(wind.find("drag"), std::string::npos) << wind;
}

}  // namespace
}  // namespace quadtune
