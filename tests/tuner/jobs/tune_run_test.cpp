// What a tuning run returns of its closing validation (tuner/jobs/tune_run.hpp): the typed
// summary that best.json, summary.json and validation.json carry, or why it could not run.
#include "tuner/jobs/tune_run.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune {
namespace {

using testing::read_file;
using testing::TempDir;

std::string job_text(int validation_runs) {
  return R"(name = "tune-run-validation"
[controller]
kind = "pc"
base_gains = "paper"
[task]
kind = "p2p"
traj = "T"
profile = "paper"
[[scenarios]]
plant = "perturbed"
[optimizer]
algorithm = "csa"
nests = 5
[budget]
max_generations = 1
[validation]
runs = )" + std::to_string(validation_runs) + "\n";
}

nlohmann::json read_json(const std::filesystem::path& p) { return nlohmann::json::parse(read_file(p)); }

TuneResult tune(const TempDir& dir, int validation_runs, ValidationExecutor* executor = nullptr) {
  const std::string text = job_text(validation_runs);
  const JobSpec job = parse_job_text(text, (dir / "job.toml").string(), dir.path());
  TuneOptions o;
  o.threads = 2;
  o.out = dir / "run";
  o.log_to_file = false;
  o.validation_executor = executor;
  return run_tuning_job(job, text, o);
}

/// A validation that cannot run: its executor fails.
class FailingExecutor final : public ValidationExecutor {
 public:
  void run(const ValidationPlan&, std::span<ValidationRunRecord>,
           const std::function<void(std::size_t)>&) override {
    throw std::runtime_error("no rank answered");
  }
};

TEST(TuneRun, ReturnsTheValidationSummaryItsFilesCarry) {
  TempDir dir("tune-run-summary");
  const TuneResult r = tune(dir, 6);
  ASSERT_TRUE(r.finished);
  ASSERT_TRUE(r.validation);
  EXPECT_FALSE(r.validation_error);
  EXPECT_EQ(r.validation->verdict.gains.runs, 6u);
  ASSERT_TRUE(r.validation->verdict.base);
  EXPECT_EQ(r.validation->base_gains_file, "paper");
  const nlohmann::json summary = to_json(*r.validation);
  EXPECT_EQ(read_json(r.out / "best.json")["validation"], summary);
  EXPECT_EQ(read_json(r.out / "summary.json")["validation"], summary);
  EXPECT_EQ(to_json(read_validation_summary(r.out / "validation.json")), summary);
}

TEST(TuneRun, AValidationThatCannotRunIsItsErrorAndTheRunStillFinishes) {
  TempDir dir("tune-run-error");
  FailingExecutor failing;
  const TuneResult r = tune(dir, 6, &failing);
  ASSERT_TRUE(r.finished);
  EXPECT_FALSE(r.validation);
  ASSERT_TRUE(r.validation_error);
  EXPECT_EQ(*r.validation_error, "no rank answered");
  const nlohmann::json error = {{"error", "no rank answered"}};
  EXPECT_EQ(read_json(r.out / "best.json")["validation"], error);
  EXPECT_EQ(read_json(r.out / "summary.json")["validation"], error);
  EXPECT_FALSE(std::filesystem::exists(r.out / "validation.json"));
}

TEST(TuneRun, WithoutValidationTheFilesSayNothingOfIt) {
  TempDir dir("tune-run-none");
  const TuneResult r = tune(dir, 0);
  ASSERT_TRUE(r.finished);
  EXPECT_FALSE(r.validation);
  EXPECT_FALSE(r.validation_error);
  EXPECT_FALSE(read_json(r.out / "best.json").contains("validation"));
  EXPECT_FALSE(read_json(r.out / "summary.json").contains("validation"));
}

}  // namespace
}  // namespace quadtune
