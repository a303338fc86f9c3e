// The phases an optimizer's run goes through, as its registry entry plans them
// (tuner/optimizers/optimizer_registry.hpp): what `tune --dry-run` shows and times.
#include "tuner/optimizers/optimizer_registry.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

StopCriteria evaluations(long n) {
  StopCriteria b;
  b.max_evaluations = n;
  return b;
}

TEST(OptimizerPhases, CuckooSearchIsOnePhaseInBatchesOfItsNests) {
  OptimizerOptions o;
  o.cuckoo.nests = 12;
  const auto p = planned_phases("cuckoo", o, 15, evaluations(600));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].algorithm, "csa");
  EXPECT_EQ(p[0].evaluations, 600);
  EXPECT_EQ(p[0].batch, 12);
  // Planned like the entry plans its evaluations: n + 2 n G after G generations.
  StopCriteria gens;
  gens.max_generations = 10;
  EXPECT_EQ(planned_phases("csa", o, 15, gens)[0].evaluations, 12 * 21);
}

TEST(OptimizerPhases, CmaesIsOnePhaseInBatchesOfItsFirstLambda) {
  OptimizerOptions o;
  const auto p = planned_phases("cmaes", o, 15, evaluations(240));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].algorithm, "cmaes");
  EXPECT_EQ(p[0].evaluations, 240);
  EXPECT_EQ(p[0].batch, cmaes_default_lambda(15));
  EXPECT_EQ(p[0].batch, 12);
  o.cmaes.lambda = 20;
  EXPECT_EQ(planned_phases("cma-es", o, 15, evaluations(240))[0].batch, 20);
  // Generations count in the dimension asked for, not the options' own.
  o.cmaes.lambda = 0;
  o.cmaes.restarts = CmaesRestarts::None;
  StopCriteria gens;
  gens.max_generations = 5;
  EXPECT_EQ(planned_phases("cmaes", o, 2, gens)[0].evaluations, 5 * cmaes_default_lambda(2));
}

TEST(OptimizerPhases, AnNloptAlgorithmIsOnePhaseOnePointAtATime) {
  for (const std::string& name : nlopt_algorithm_names()) {
    SCOPED_TRACE(name);
    const auto p = planned_phases(name, {}, 6, evaluations(300));
    ASSERT_EQ(p.size(), 1u);
    EXPECT_EQ(p[0].algorithm, name);
    EXPECT_EQ(p[0].evaluations, 300);
    EXPECT_EQ(p[0].batch, 1);
  }
}

TEST(OptimizerPhases, AutoIsItsPlanTheLocalPhaseInStencilsThenCmaesInPopulations) {
  for (long budget : {0L, 300L, 1500L}) {
    SCOPED_TRACE(budget);
    OptimizerOptions o;
    const auto p = planned_phases("auto", o, 15, evaluations(budget));
    ASSERT_EQ(p.size(), 3u);
    EXPECT_EQ(p[0].algorithm, "implicit-filtering");
    EXPECT_EQ(p[0].batch, 8) << "a block of 4 gains";
    EXPECT_EQ(p[1].algorithm, "cmaes");
    EXPECT_EQ(p[1].batch, 8);  // the polish: one batch of lanes
    EXPECT_EQ(p[2].batch, cmaes_default_lambda(15));
  }
}

TEST(OptimizerPhases, AutoIsItsPlanTheLocalPhaseOneAtATimeThenCmaesInPopulations) {
  for (long budget : {0L, 300L, 1500L}) {
    SCOPED_TRACE(budget);
    OptimizerOptions o;
    o.portfolio.batch = 1;
    o.portfolio.local_share = 0.5;
    const auto p = planned_phases("auto", o, 15, evaluations(budget));
    const auto plan = auto_plan(o.portfolio, 15, budget);
    ASSERT_EQ(p.size(), plan.size());
    ASSERT_EQ(p.size(), 2u);
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(p[i].algorithm, plan[i].algorithm);
      EXPECT_EQ(p[i].evaluations, plan[i].evaluations);
    }
    EXPECT_EQ(p[0].batch, 1);
    // auto's CMA-ES runs at its default population, whatever [optimizer] says of CMA-ES.
    EXPECT_EQ(p[1].batch, cmaes_default_lambda(15));
  }
}

TEST(OptimizerPhases, EveryEntryPlansItsPhasesAndOnePhaseIsItsPlannedEvaluations) {
  const OptimizerOptions o;
  for (const OptimizerEntry& e : optimizer_registry()) {
    SCOPED_TRACE(e.name);
    ASSERT_NE(e.phases, nullptr);
    const auto p = planned_phases(e.name, o, 4, evaluations(200));
    ASSERT_FALSE(p.empty());
    for (const OptimizerPhase& ph : p) EXPECT_GE(ph.batch, 1);
    long sum = 0;
    for (const OptimizerPhase& ph : p) sum += ph.evaluations;
    EXPECT_EQ(sum, planned_evaluations(e.name, o, evaluations(200)));
  }
}

TEST(OptimizerPhases, AnUnknownAlgorithmIsRefusedAsMakeOptimizerRefusesIt) {
  try {
    (void)planned_phases("simplex", {}, 2, evaluations(10));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("algorithm = simplex: expected one of auto, csa, cuckoo"))
        << e.what();
  }
}

TEST(AlgorithmSpec, AnAlgorithmWithItsKeysInOneWord) {
  const AlgorithmSpec s = parse_algorithm_spec("CMAES/sigma0=0.05/restarts=none/lambda=8");
  EXPECT_EQ(s.name, "cmaes");
  EXPECT_EQ(s.label, "cmaes/sigma0=0.05/restarts=none/lambda=8");
  EXPECT_EQ(s.options.cmaes.sigma0, 0.05);
  EXPECT_EQ(s.options.cmaes.restarts, CmaesRestarts::None);
  EXPECT_EQ(s.options.cmaes.lambda, 8);
  const AlgorithmSpec a = parse_algorithm_spec("auto/batch=1");
  EXPECT_EQ(a.label, "auto/batch=1");
  EXPECT_EQ(a.options.portfolio.batch, 1);
  EXPECT_EQ(parse_algorithm_spec("ln_sbplx").label, "LN_SBPLX");
}

TEST(AlgorithmSpec, BadKeysAndValuesAreRefusedAsTheJobFileWouldRefuseThem) {
  const auto message = [](const std::string& spec) {
    try {
      (void)parse_algorithm_spec(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message("banana").find("algorithm banana: expected one of"), std::string::npos);
  EXPECT_NE(message("auto/batch").find("\"batch\": expected key=value"), std::string::npos);
  EXPECT_NE(message("auto/batch=-2").find("optimizer.batch = -2"), std::string::npos) << message("auto/batch=-2");
  EXPECT_NE(message("auto/nests=5").find("optimizer.nests: belongs to csa"), std::string::npos) << message("auto/nests=5");
  EXPECT_NE(message("cmaes/restarts=twice").find("restarts"), std::string::npos) << message("cmaes/restarts=twice");
}

}  // namespace
}  // namespace quadtune
