// data/jobs/default-pc-p2p.toml, the job README's first command runs (issue 29, item 4): a
// robust tuning — PC on the paper's perturbed plant crossed with an uncertainty set of drawn
// vehicles and winds, a robust aggregate, Theorem 1 as a constraint, `auto` — whose gains must
// fly better than the gains it starts from. Here: the job's configuration, and a copy of it on
// a short budget whose gains meet Theorem 1 and beat the base gains on held-out draws. The
// full run's measured outcome (200 held-out runs, run time) is in bench/results/default-job.md;
// this is not a timed test.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <string>

#include "test_support.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/robust/robust_aggregate.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

const std::string kDefaultJob = source_path("data/jobs/default-pc-p2p.toml");

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }
std::string quote(const fs::path& p) { return std::string("'").append(p.string()).append("'"); }

bool draws_key(const JobSpec& j, const std::string& key) {
  return std::any_of(j.uncertainty.parameters.begin(), j.uncertainty.parameters.end(),
                     [&](const UncertainParameter& p) { return p.target->key == key; });
}

TEST(DefaultJob, TunesPcWithAutoOnAnUncertaintySetARobustAggregateAndTheorem1) {
  const JobSpec j = load_job_file(kDefaultJob).spec;
  EXPECT_EQ(j.name, "default-pc-p2p");
  EXPECT_EQ(j.output, fs::path("runs/default-pc-p2p"));  // what scripts/quickstart reads
  EXPECT_EQ(j.controller, ControllerKind::PC);
  EXPECT_EQ(j.algorithm, "auto");
  // The paper's perturbed plant (drag, gyroscopic torque, noise), crossed with the draws.
  ASSERT_FALSE(j.scenarios.empty());
  for (const JobScenario& s : j.scenarios) {
    const DisturbanceTerms t = s.scenario.terms();
    EXPECT_TRUE(t.drag && t.gyroscopic && t.noise) << s.label;
  }
  ASSERT_FALSE(j.uncertainty.empty());
  EXPECT_GE(j.uncertainty.samples, 8u);
  for (const char* key : {"m", "Ixx", "Iyy", "Izz", "wind_x", "wind_y"})
    EXPECT_TRUE(draws_key(j, key)) << "the set draws " << key;
  EXPECT_TRUE(j.aggregate.kind == AggregateKind::CVaR || j.aggregate.kind == AggregateKind::Worst)
      << aggregate_kind_name(j.aggregate.kind);
  EXPECT_TRUE(j.constraints.theorem1);
  EXPECT_EQ(j.validation.runs, 200);
  EXPECT_GT(j.budget.max_evaluations, 0);
}

TEST(DefaultJob, OnAShortBudgetItsGainsMeetTheorem1AndBeatTheBaseGainsOnHeldOutDraws) {
  TempDir d("default-job");
  // The job as shipped, with a short budget, a small validation, and its base gains by an
  // absolute path (the copy lives elsewhere).
  std::string text = read_file(kDefaultJob);
  const std::regex budget(R"(max_evaluations\s*=\s*\d+)");
  ASSERT_TRUE(std::regex_search(text, budget));
  text = std::regex_replace(text, budget, "max_evaluations = 120");
  const std::regex base(R"(base_gains\s*=\s*"[^"]*")");
  ASSERT_TRUE(std::regex_search(text, base));
  text = std::regex_replace(text, base,
                            "base_gains = \"" + source_path("data/gains/untuned/pc.json") + "\"");
  const std::size_t validation = text.find("[validation]");
  ASSERT_NE(validation, std::string::npos) << "the job names its validation runs";
  const std::regex runs(R"(runs\s*=\s*\d+)");
  std::string tail = text.substr(validation);
  ASSERT_TRUE(std::regex_search(tail, runs));
  text = text.substr(0, validation) +
         std::regex_replace(tail, runs, "runs = 50", std::regex_constants::format_first_only);
  write_file(d / "short.toml", text);

  const auto t = run_quadtune("tune " + quote(d / "short.toml") + " --out " + quote(d / "run") +
                              " --threads 2 --quiet");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const nlohmann::json best = read_json(d / "run/best.json");
  EXPECT_EQ(best["evaluations"], 120);
  EXPECT_EQ(best["algorithm"], "auto");
  EXPECT_LT(best["cost"].get<double>(), best["base_cost"].get<double>());

  // Theorem 1 at the nominal mass (the job's constraint holds it at every mass it can draw).
  const auto c = run_quadtune("check-gains --gains " + quote(d / "run/best.json"));
  EXPECT_EQ(c.exit_code, 0) << c.out << c.err;

  // The held-out runs of the tune's validation, and the base gains on the very same runs.
  const nlohmann::json tuned = read_json(d / "run/validation.json");
  ASSERT_EQ(tuned["runs"], 50);
  EXPECT_EQ(tuned["failures"], 0) << tuned["failed_runs"].dump(1);
  const auto v = run_quadtune("validate " + source_path("data/gains/untuned/pc.json") + " --job " +
                              quote(d / "short.toml") + " --runs 50 --seed " +
                              tuned["seed"].dump() + " --threads 2 --quiet --out " +
                              quote(d / "base"));
  ASSERT_TRUE(v.exit_code == 0 || v.exit_code == 1) << v.err;
  const nlohmann::json base_v = read_json(d / "base/validation.json");
  ASSERT_EQ(base_v["runs"], 50);
  EXPECT_LT(tuned["median_L"].get<double>(), base_v["median_L"].get<double>());
}

}  // namespace
}  // namespace quadtune
