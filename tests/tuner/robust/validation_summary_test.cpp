// The typed summary of a validation (tuner/robust/validation_summary.hpp): one writer and one
// reader, which give back what was written, name the file and the key of what is wrong, and
// read the summaries written before the base comparison.
#include "tuner/robust/validation_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::TempDir;
using testing::write_file;

ValidationFigures figures(std::size_t runs, std::size_t failures, std::optional<double> median,
                          std::optional<double> worst) {
  ValidationFigures f;
  f.runs = runs;
  f.failures = failures;
  f.completed = runs - failures;
  f.failure_upper_95 = 1.0 - std::pow(0.05, 1.0 / static_cast<double>(runs));
  f.median_L = median;
  f.worst_L = worst;
  f.infeasible_fraction = 0.0125;
  for (const std::string& kind : validation_failure_kinds())
    f.reasons.emplace_back(kind, kind == "theorem1" ? failures : 0);
  return f;
}

/// A tuned set against its base, held to Theorem 1 with the job's epsilons.
ValidationSummary against_base() {
  ValidationSummary s;
  s.verdict = validation_verdict(figures(200, 2, 43.25, 51.5), figures(200, 0, 44.5, 47.0), false, true,
                                 "the tuned gains");
  s.seed = 18446744073709551615ULL;  // every bit of a seed survives
  s.limits = ValidationLimits{0.02, true, {0.5, 2.5, 1.25}};
  s.base_gains_file = "paper";
  return s;
}

std::string error_of(const nlohmann::json& j) {
  try {
    (void)validation_summary_from_json(j, "runs/x/validation.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ValidationSummary, WritesTheVerdictsSummaryThenSeedLimitsAndTheBasesFile) {
  const nlohmann::json j = to_json(against_base());
  nlohmann::json expected = verdict_summary_json(against_base().verdict);
  expected["seed"] = 18446744073709551615ULL;
  expected["limits"] = {{"max_infeasible_fraction", 0.02}, {"theorem1", true}, {"theorem1_epsilon", {0.5, 2.5, 1.25}}};
  expected["base"]["gains_file"] = "paper";
  EXPECT_EQ(j.dump(2), expected.dump(2));
  // Without Theorem 1 the epsilons say nothing and are left out; without a base, no file.
  ValidationSummary alone = against_base();
  alone.verdict = validation_verdict(figures(50, 0, 40.0, 41.0), std::nullopt, false, false, "the gains");
  alone.limits->theorem1 = false;
  alone.base_gains_file.reset();
  const nlohmann::json a = to_json(alone);
  EXPECT_FALSE(a["limits"].contains("theorem1_epsilon"));
  EXPECT_TRUE(a["base"].is_null());
}

TEST(ValidationSummary, ReadsBackWhatItWroteByteForByte) {
  for (const ValidationSummary& s : {against_base(), [] {
         ValidationSummary every_run_failed;
         every_run_failed.verdict = validation_verdict(figures(10, 10, std::nullopt, std::nullopt), std::nullopt,
                                                       true, false, "the gains");
         every_run_failed.seed = 2;
         every_run_failed.limits = ValidationLimits{};
         return every_run_failed;
       }()}) {
    const std::string text = to_json(s).dump(2);
    const ValidationSummary back = validation_summary_from_json(nlohmann::json::parse(text), "v.json");
    EXPECT_EQ(to_json(back).dump(2), text);
    EXPECT_EQ(back.seed, s.seed);
    EXPECT_EQ(back.base_gains_file, s.base_gains_file);
    EXPECT_EQ(back.verdict.headline(), s.verdict.headline());
    EXPECT_EQ(back.verdict.refused(), s.verdict.refused());
    EXPECT_EQ(back.verdict.gains.median_L, s.verdict.gains.median_L);
    ASSERT_TRUE(back.limits);
    EXPECT_EQ(back.limits->theorem1, s.limits->theorem1);
    EXPECT_EQ(back.limits->max_infeasible_fraction, s.limits->max_infeasible_fraction);
  }
}

TEST(ValidationSummary, ReadsAFileAndNamesItWhenItCannot) {
  TempDir dir("validation-summary");
  write_file(dir / "validation.json", to_json(against_base()).dump(2) + "\n");
  const ValidationSummary s = read_validation_summary(dir / "validation.json");
  EXPECT_EQ(to_json(s), to_json(against_base()));

  const std::string missing = (dir / "none.json").string();
  EXPECT_THROW(
      {
        try {
          (void)read_validation_summary(missing);
        } catch (const std::runtime_error& e) {
          EXPECT_EQ(std::string(e.what()), missing + ": cannot read");
          throw;
        }
      },
      std::runtime_error);
  write_file(dir / "torn.json", "{\"runs\": 2");
  try {
    (void)read_validation_summary(dir / "torn.json");
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "torn.json").string() + ": not JSON");
  }
}

TEST(ValidationSummary, AMissingKeyOrAWrongTypeNamesTheSourceAndTheKey) {
  const nlohmann::json good = to_json(against_base());
  nlohmann::json j = good;
  j.erase("seed");
  EXPECT_EQ(error_of(j), "runs/x/validation.json: seed: missing");
  j = good;
  j.erase("completed");
  EXPECT_EQ(error_of(j), "runs/x/validation.json: completed: missing");
  j = good;
  j["failures"] = "2";
  EXPECT_EQ(error_of(j), "runs/x/validation.json: failures = \"2\": expected a whole number >= 0");
  j = good;
  j["runs"] = -1;
  EXPECT_EQ(error_of(j), "runs/x/validation.json: runs = -1: expected a whole number >= 0");
  j = good;
  j["median_L"] = "low";
  EXPECT_EQ(error_of(j), "runs/x/validation.json: median_L = \"low\": expected a number or null");
  j = good;
  j["base"]["failures"] = 1.5;
  EXPECT_EQ(error_of(j), "runs/x/validation.json: base.failures = 1.5: expected a whole number >= 0");
  j = good;
  j["failure_reasons"]["diverged"] = true;
  EXPECT_EQ(error_of(j), "runs/x/validation.json: failure_reasons.diverged = true: expected a whole number >= 0");
  j = good;
  j["limits"]["theorem1"] = 1;
  EXPECT_EQ(error_of(j), "runs/x/validation.json: limits.theorem1 = 1: expected true or false");
  j = good;
  j["limits"]["theorem1_epsilon"] = {1.0, 2.0};
  EXPECT_EQ(error_of(j), "runs/x/validation.json: limits.theorem1_epsilon = [1.0,2.0]: expected three numbers");
  EXPECT_EQ(error_of(nlohmann::json::array()), "runs/x/validation.json: not a validation summary (a JSON object)");
}

TEST(ValidationSummary, ASummaryFromBeforeTheBaseComparisonReadsWithTheVerdictsDefaults) {
  // validation.json as `reproduce` wrote it before the verdict: figures and seed only.
  const nlohmann::json old = {{"runs", 200},        {"failures", 0},     {"completed", 200},
                              {"failure_upper_95", 0.0149}, {"median_L", 62.0}, {"worst_L", nullptr},
                              {"infeasible_fraction", 0.01}, {"seed", 2}};
  const ValidationSummary s = validation_summary_from_json(old, "old.json");
  EXPECT_EQ(s.seed, 2u);
  EXPECT_FALSE(s.limits);
  EXPECT_FALSE(s.base_gains_file);
  EXPECT_FALSE(s.verdict.base);
  EXPECT_FALSE(s.verdict.refused());
  EXPECT_EQ(s.verdict.subject, "the gains");
  EXPECT_EQ(s.verdict.gains.median_L, 62.0);
  EXPECT_FALSE(s.verdict.gains.worst_L);
}

}  // namespace
}  // namespace quadtune
