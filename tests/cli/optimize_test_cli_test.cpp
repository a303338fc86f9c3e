// Runs the built quadtune binary's optimize-test subcommand.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using quadtune::testing::CommandResult;

/// `quadtune optimize-test ARGS`, stdout and stderr apart.
CommandResult run_cli(const std::string& args) {
  return quadtune::testing::run_quadtune("optimize-test " + args);
}

TEST(OptimizeTestCli, PrintsOneJsonObjectWithTheResult) {
  const CommandResult r = run_cli("--function sphere --dim 3 --algorithm csa --evals 600 --seed 4 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("algorithm"), "csa");
  EXPECT_EQ(j.at("function"), "sphere");
  EXPECT_EQ(j.at("dim"), 3);
  EXPECT_EQ(j.at("seed"), 4);
  EXPECT_EQ(j.at("evals"), 600);  // 15 + 30 * 19 + 15 (the Lévy half of generation 20)
  EXPECT_EQ(j.at("stop_reason"), "max_evaluations");
  EXPECT_EQ(j.at("best_x").size(), 3u);
  EXPECT_LT(j.at("best_f").get<double>(), 1.0);
  EXPECT_GE(j.at("wall_s").get<double>(), 0.0);
}

TEST(OptimizeTestCli, SameSeedSameResultAcrossThreadCounts) {
  const auto a = nlohmann::json::parse(run_cli("--function ackley --dim 2 --evals 300 --seed 8 --threads 1").out);
  const auto b = nlohmann::json::parse(run_cli("--function ackley --dim 2 --evals 300 --seed 8 --threads 2").out);
  EXPECT_EQ(a.at("best_f"), b.at("best_f"));
  EXPECT_EQ(a.at("best_x"), b.at("best_x"));
}

TEST(OptimizeTestCli, RunsAnNloptAlgorithm) {
  const CommandResult r = run_cli("--function rosenbrock --dim 2 --algorithm ln_sbplx --evals 200 --shift 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("algorithm"), "LN_SBPLX");
  EXPECT_LE(j.at("evals").get<long>(), 200);
}

TEST(OptimizeTestCli, UnknownAlgorithmIsAUsageErrorWithExitCodeTwo) {
  const CommandResult r = run_cli("--function sphere --algorithm simplex");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("quadtune: error: --algorithm = simplex: expected one of auto, csa, cuckoo, cmaes, cma-es, nsga2, nsga-ii, GN_DIRECT"),
            std::string::npos)
      << r.err;
}

TEST(OptimizeTestCli, UnknownFunctionAndBadOptionsAreUsageErrors) {
  CommandResult r = run_cli("--function foo");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--function = foo: expected one of sphere, rosenbrock, ackley, rastrigin, griewank"),
            std::string::npos)
      << r.err;
  r = run_cli("--nests 3");
  EXPECT_EQ(r.exit_code, 2);
  // The flag set the value, so the message names the flag, not the job-file key.
  EXPECT_NE(r.err.find("--nests = 3: must be at least 5"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("optimizer.nests"), std::string::npos) << r.err;
  r = run_cli("--pa 1.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--pa = 1.5: must be in [0, 1]"), std::string::npos) << r.err;
}

}  // namespace
