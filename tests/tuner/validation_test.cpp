// Monte-Carlo validation (tuner/validation.hpp): the failure bound on a known failure rate,
// determinism across thread counts, the envelope and histogram, the report's well-formedness.
#include <gtest/gtest.h>

#include <filesystem>
#include <numeric>

#include "core/gain_set.hpp"
#include "core/simd/lane_batch.hpp"
#include "tuner/clopper_pearson.hpp"
#include "tuner/job.hpp"
#include "tuner/validation.hpp"
#include "xml_wellformed.hpp"

namespace quadtune {
namespace {

// Three scenarios; validation run i is on scenario i mod 3. Without [uncertainty] each runs
// under the perturbed preset: "heavy" (5x the mass and inertia, clipped rotors) cannot fly and
// leaves the position limit within seconds, the two light ones complete. So exactly a third of
// the runs fail, whatever the noise seeds.
const char* kKnownFailuresJob = R"(name = "known-failures"
[controller]
kind = "pc"
base_gains = "paper"
[task]
kind = "p2p"
traj = "T"
profile = "paper"
[[scenarios]]
label = "light"
plant = "nominal"
[[scenarios]]
label = "light again"
plant = "nominal"
seed = 5
[[scenarios]]
label = "heavy"
plant = "perturbed"
perturbation_factor = 5
actuator = "clipped"
[optimizer]
algorithm = "csa"
nests = 5
[budget]
max_generations = 1
)";

JobSpec known_failures_job() {
  return parse_job_text(kKnownFailuresJob, "known-failures.toml", QUADTUNE_SOURCE_DIR);
}

GainSet untuned_pc() {
  return read_gain_set(std::filesystem::path(QUADTUNE_SOURCE_DIR) / "data/gains/untuned/pc.json");
}

ValidationRunOptions options(std::size_t runs, int threads) {
  ValidationRunOptions o;
  o.runs = runs;
  o.threads = threads;
  o.gains_file = "data/gains/untuned/pc.json";
  return o;
}

TEST(Validation, AKnownFailureRateGivesItsCountAndTheClopperPearsonBound) {
  const JobSpec job = known_failures_job();
  const ValidationResult r = validate_gains(job, untuned_pc(), options(12, 2));
  ASSERT_EQ(r.run.size(), 12u);
  ASSERT_EQ(r.failures.size(), 4u);
  for (std::size_t k = 0; k < r.failures.size(); ++k) {
    const ValidationRun& v = r.run[r.failures[k]];
    EXPECT_EQ(r.failures[k], 3 * k + 2);
    EXPECT_EQ(v.scenario, 2u);
    EXPECT_EQ(v.run, 3 * k + 3);
    EXPECT_TRUE(v.label.starts_with("heavy")) << v.label;
    EXPECT_TRUE(v.failed);
    EXPECT_NE(v.status, RunStatus::Completed);
    EXPECT_LT(v.t_end, 25.0);
  }
  EXPECT_EQ(r.completed, 8u);
  EXPECT_EQ(r.bound.failures, 4u);
  EXPECT_EQ(r.bound.runs, 12u);
  EXPECT_DOUBLE_EQ(r.bound.estimate, 4.0 / 12.0);
  EXPECT_EQ(r.bound.upper, clopper_pearson_upper(4, 12, 0.95));
  EXPECT_GT(r.bound.upper, 1.0 / 3.0);
  // The worst runs are the failures (their objective is the divergence penalty).
  ASSERT_EQ(r.worst.size(), 5u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(r.run[r.worst[k]].failed);
  EXPECT_FALSE(r.run[r.worst[4]].failed);
  // Median and worst L are over the completed runs only.
  ASSERT_TRUE(r.median_L && r.worst_L);
  EXPECT_LT(*r.worst_L, 1e3);
  EXPECT_LE(*r.median_L, *r.worst_L);
  // Summary as best.json carries it.
  const nlohmann::json s = validation_summary_json(r);
  for (const char* k : {"runs", "failures", "failure_upper_95", "median_L", "worst_L",
                        "infeasible_fraction", "seed"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["failures"], 4);
  EXPECT_EQ(s["seed"], 2);  // default: uncertainty seed (1) + 1
}

TEST(Validation, NoFailureGivesTheZeroFailureBound) {
  JobSpec job = known_failures_job();
  job.scenarios.pop_back();  // only the light ones
  const ValidationResult r = validate_gains(job, untuned_pc(), options(10, 2));
  EXPECT_TRUE(r.failures.empty());
  EXPECT_EQ(r.completed, 10u);
  EXPECT_DOUBLE_EQ(r.bound.upper, 1.0 - std::pow(0.05, 1.0 / 10.0));
}

TEST(Validation, ResultsAreTheSameAtOneAndTwoThreads) {
  const JobSpec job = known_failures_job();
  const ValidationResult a = validate_gains(job, untuned_pc(), options(9, 1));
  const ValidationResult b = validate_gains(job, untuned_pc(), options(9, 2));
  EXPECT_EQ(validation_json(a).dump(), validation_json(b).dump());
  EXPECT_EQ(validation_html(a), validation_html(b));
}

TEST(Validation, ResultsAreTheSameInLanesAndOneRunAtATime) {
  // 20 runs over three scenarios: batches of 7, 7 and 6 (each scenario's runs together),
  // a third of them diverging, the envelope recorded through each lane's sink.
  const JobSpec job = known_failures_job();
  set_lane_target(LaneTarget::Off);
  const ValidationResult one = validate_gains(job, untuned_pc(), options(20, 2));
  set_lane_target(LaneTarget::Auto);
  const ValidationResult lanes = validate_gains(job, untuned_pc(), options(20, 2));
  EXPECT_EQ(validation_json(one).dump(), validation_json(lanes).dump());
  EXPECT_EQ(validation_html(one), validation_html(lanes));
  ASSERT_FALSE(lanes.envelope.t.empty());
  EXPECT_EQ(lanes.failures.size(), 6u);
}

TEST(Validation, EnvelopeAndHistogramDescribeTheRuns) {
  const JobSpec job = known_failures_job();
  const ValidationResult r = validate_gains(job, untuned_pc(), options(6, 2));
  const ValidationEnvelope& e = r.envelope;
  ASSERT_FALSE(e.t.empty());
  EXPECT_NEAR(e.t[1] - e.t[0], 0.1, 1e-12);
  EXPECT_NEAR(e.t.back(), 25.0, 1e-9);  // the completed runs reach Ts
  for (std::size_t b = 0; b < e.t.size(); ++b) {
    EXPECT_LE(e.median[b], e.p95[b]);
    EXPECT_LE(e.p95[b], e.max[b]);
  }
  EXPECT_EQ(e.runs.front(), 6u);  // every run at t = 0
  EXPECT_EQ(e.runs.back(), 4u);   // the heavy ones stopped early
  const auto& h = r.histogram;
  ASSERT_EQ(h.edges.size(), h.counts.size() + 1);
  EXPECT_EQ(std::accumulate(h.counts.begin(), h.counts.end(), std::size_t{0}), r.completed);
  EXPECT_DOUBLE_EQ(h.edges.front(), *std::min_element(h.edges.begin(), h.edges.end()));
}

TEST(Validation, HistogramOfEqualValuesHasOneBin) {
  const ValidationHistogram h = histogram_of({3.0, 3.0, 3.0});
  ASSERT_EQ(h.counts.size(), 1u);
  EXPECT_EQ(h.counts[0], 3u);
  const ValidationHistogram g = histogram_of({0.0, 1.0, 2.0, 3.0});
  ASSERT_EQ(g.counts.size(), 2u);
  EXPECT_EQ(g.counts[0], 2u);
  EXPECT_EQ(g.counts[1], 2u);
  EXPECT_DOUBLE_EQ(g.edges.back(), 3.0);
}

TEST(Validation, ReportIsWellFormedAndSelfContained) {
  const JobSpec job = known_failures_job();
  const ValidationResult r = validate_gains(job, untuned_pc(), options(6, 2));
  const std::string html = validation_html(r);
  EXPECT_EQ(testing::xml_problem(html), "");
  std::string rest = html;
  for (const std::string ns : {"xmlns=\"http://www.w3.org/1999/xhtml\"",
                               "xmlns=\"http://www.w3.org/2000/svg\""})
    for (std::size_t p; (p = rest.find(ns)) != std::string::npos;) rest.erase(p, ns.size());
  for (const char* bad : {"http://", "https://", "<script", "<link", "<img", "url("})
    EXPECT_EQ(rest.find(bad), std::string::npos) << bad;
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("--validation-run 3 --validation-runs 6 --validation-seed 2"), std::string::npos);
  // validation.json lists every failure with the command that reproduces it.
  const nlohmann::json j = validation_json(r);
  ASSERT_EQ(j["failed_runs"].size(), 2u);
  EXPECT_EQ(j["failed_runs"][0]["reproduce"],
            "quadtune simulate --job known-failures.toml --gains data/gains/untuned/pc.json "
            "--validation-run 3 --validation-runs 6 --validation-seed 2");
}

TEST(Validation, RefusesGainsOfAnotherControllerAndNoRuns) {
  const JobSpec job = known_failures_job();
  const GainSet wc = read_gain_set(std::filesystem::path(QUADTUNE_SOURCE_DIR) / "data/gains/untuned/wc.json");
  EXPECT_THROW((void)validate_gains(job, wc, options(3, 1)), std::invalid_argument);
  EXPECT_THROW((void)validate_gains(job, untuned_pc(), options(0, 1)), std::invalid_argument);
}

TEST(Validation, ReproduceCommandQuotesPathsTheShellWouldSplit) {
  EXPECT_EQ(reproduce_command("my jobs/a.toml", "it's.json", 4, 10, 7),
            "quadtune simulate --job 'my jobs/a.toml' --gains 'it'\\''s.json' --validation-run 4 "
            "--validation-runs 10 --validation-seed 7");
}

}  // namespace
}  // namespace quadtune
