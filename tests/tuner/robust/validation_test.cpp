// Monte-Carlo validation (tuner/robust/validation.hpp): the failure bound on a known failure rate,
// determinism across thread counts, the envelope and histogram, the report's well-formedness.
#include <gtest/gtest.h>

#include <filesystem>
#include <numeric>

#include "core/gain_set.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/theorem1.hpp"
#include "report/markdown_table.hpp"
#include "tuner/robust/clopper_pearson.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/robust/validation.hpp"
#include "known_failures_job.hpp"
#include "test_support.hpp"
#include "xml_wellformed.hpp"

namespace quadtune {
namespace {

// Three scenarios; validation run i is on scenario i mod 3, and "heavy" cannot fly: exactly a
// third of the runs fail, whatever the noise seeds (known_failures_job.hpp).
JobSpec known_failures_job() {
  return testing::known_failures_job_builder().spec("known-failures.toml", QUADTUNE_SOURCE_DIR);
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
  const nlohmann::json s = to_json(validation_summary(r));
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

JobSpec light_job() {
  JobSpec job = known_failures_job();
  job.scenarios.pop_back();  // only the light ones: every run flies to the end
  return job;
}

TEST(Validation, MotorCurrentBeyondTheRotorRangeForMoreThanTheLimitFails) {
  // The paper's PC gains fly every held-out run to the end, but ask the rotors for speeds
  // outside [0, w_max] for several per cent of each flight.
  JobSpec job = light_job();
  const GainSet paper = paper_gains(ControllerKind::PC);
  job.validation.max_infeasible_fraction = 1.0;  // off: only divergence could fail a run
  const ValidationResult off = validate_gains(job, paper, options(6, 2));
  ASSERT_TRUE(off.failures.empty());
  double lo = 1.0, hi = 0.0;
  for (const ValidationRun& v : off.run) {
    EXPECT_TRUE(v.completed);
    lo = std::min(lo, v.infeasible_fraction);
    hi = std::max(hi, v.infeasible_fraction);
  }
  ASSERT_GT(lo, 0.01) << "the case needs runs beyond the default limit";

  job.validation.max_infeasible_fraction = 0.01;  // the default
  const ValidationResult r = validate_gains(job, paper, options(6, 2));
  ASSERT_EQ(r.failures.size(), r.runs);
  for (const ValidationRun& v : r.run) {
    EXPECT_TRUE(v.failed);
    EXPECT_TRUE(v.completed);  // it flew: its L still counts in the median
    ASSERT_EQ(v.reasons.size(), 1u);
    EXPECT_EQ(v.reasons[0].kind, "infeasible_current");
    EXPECT_NE(v.reasons[0].text.find("> limit 1 %"), std::string::npos) << v.reasons[0].text;
  }
  EXPECT_EQ(r.completed, r.runs);
  EXPECT_EQ(r.median_L, off.median_L);
  // The bound counts every failure, whatever its reason.
  EXPECT_EQ(r.bound.upper, clopper_pearson_upper(r.runs, r.runs, 0.95));
  const nlohmann::json j = validation_json(r);
  EXPECT_EQ(j["failure_reasons"]["infeasible_current"], r.runs);
  EXPECT_EQ(j["failed_runs"][0]["reasons"][0]["kind"], "infeasible_current");
  EXPECT_EQ(j["comparison"]["refused"], true);

  // A run fails only above the limit: at the largest run's fraction none does.
  job.validation.max_infeasible_fraction = hi;
  EXPECT_TRUE(validate_gains(job, paper, options(6, 2)).failures.empty());
  job.validation.max_infeasible_fraction = lo;
  const std::size_t above = static_cast<std::size_t>(std::count_if(
      off.run.begin(), off.run.end(), [&](const ValidationRun& v) { return v.infeasible_fraction > lo; }));
  EXPECT_EQ(validate_gains(job, paper, options(6, 2)).failures.size(), above);
}

TEST(Validation, PcGainsThatBreakTheorem1AtTheDrawnMassFail) {
  JobSpec job = light_job();
  job.validation.max_infeasible_fraction = 1.0;  // Theorem 1 alone
  // Less damping than (42) asks of the heavier drawn vehicle: min(Kd) > m e2 grows with m, so
  // a kd between 2 m_nominal and 2 m_drawn meets the theorem at the nominal mass only.
  const double m_nominal = job.scenarios.front().scenario.vehicle.m;
  const double m_drawn = m_nominal * job.scenarios.front().scenario.perturbation_factor;
  ASSERT_GT(m_drawn, m_nominal);
  GainSet g = untuned_pc();
  for (const char* kd : {"kd_x", "kd_y", "kd_z"}) {
    const auto it = std::find(g.names.begin(), g.names.end(), kd);
    g.values[it - g.names.begin()] = m_nominal + m_drawn;  // e2 = 2: halfway between the bounds
  }
  const PcGains pc = PcGains::from_vector(ordered_gain_values(g));
  ASSERT_TRUE(theorem1_met(check_theorem1(pc, m_nominal)));
  ASSERT_FALSE(theorem1_met(check_theorem1(pc, m_drawn)));

  const ValidationResult on = validate_gains(job, g, options(6, 2));
  job.validation.theorem1 = false;
  const ValidationResult off = validate_gains(job, g, options(6, 2));
  EXPECT_TRUE(off.failures.empty());
  ASSERT_EQ(on.failures.size(), on.runs);
  for (const ValidationRun& v : on.run) {
    EXPECT_DOUBLE_EQ(v.mass, m_drawn);
    ASSERT_EQ(v.reasons.size(), 1u);
    EXPECT_EQ(v.reasons[0].kind, "theorem1");
    for (const Theorem1Condition& c : check_theorem1(pc, v.mass))
      EXPECT_EQ(v.reasons[0].text.find("(" + c.id + ")") != std::string::npos, !c.met)
          << c.id << ": " << v.reasons[0].text;
    EXPECT_NE(v.reasons[0].text.find("at mass m = " + report::format_significant(m_drawn, 6) + " kg"),
              std::string::npos)
        << v.reasons[0].text;
  }
  EXPECT_EQ(on.median_L, off.median_L);  // the same flights, judged by one more rule
}

TEST(Validation, TheBaseGainsFlyTheSameDrawsInTheSamePass) {
  JobSpec job = known_failures_job();  // base_gains = "paper"
  const ValidationComparison c = validate_against_base(job, untuned_pc(), options(9, 2), "the tuned gains");
  ASSERT_TRUE(c.base);
  EXPECT_FALSE(c.same_as_base);
  // Each set's runs are exactly those of its own validation.
  const ValidationResult alone = validate_gains(job, untuned_pc(), options(9, 2));
  ValidationRunOptions po = options(9, 2);
  po.gains_file = "paper";
  const ValidationResult base_alone = validate_gains(job, paper_gains(ControllerKind::PC), po);
  EXPECT_EQ(validation_json(c.gains)["run_list"].dump(), validation_json(alone)["run_list"].dump());
  EXPECT_EQ(validation_json(*c.base)["run_list"].dump(), validation_json(base_alone)["run_list"].dump());
  // The paper's gains are reproduced without --gains (simulate's default).
  EXPECT_TRUE(c.base->paper_gains);
  EXPECT_EQ(reproduce_command(*c.base, 3).find("--gains"), std::string::npos) << reproduce_command(*c.base, 3);
  // validation.json: the base block and the comparison, decided by the verdict.
  const nlohmann::json j = validation_json(c);
  EXPECT_EQ(j["base"]["failures"], c.base->failures.size());
  EXPECT_EQ(j["base"]["median_L"], *c.base->median_L);
  EXPECT_EQ(j["base"]["failed_runs"].size(), c.base->failures.size());
  const ValidationVerdict v = verdict_of(c);
  EXPECT_EQ(j["comparison"]["verdict"], v.name());
  EXPECT_EQ(j["comparison"]["higher_median"], *c.gains.median_L > *c.base->median_L);
  const std::string html = validation_html(c);
  EXPECT_EQ(testing::xml_problem(html), "");
  EXPECT_NE(html.find("Failures of the base gains"), std::string::npos);
  // The base itself: nothing to compare, one set of runs.
  const ValidationComparison same = validate_against_base(job, paper_gains(ControllerKind::PC), options(3, 1));
  EXPECT_TRUE(same.same_as_base);
  EXPECT_FALSE(same.base);
}

TEST(Validation, ValidationJsonReadsBackAsTheSummaryItBeginsWith) {
  const JobSpec job = known_failures_job();
  const ValidationComparison c = validate_against_base(job, untuned_pc(), options(6, 2), "the tuned gains");
  testing::TempDir dir("validation-read-back");
  write_validation(dir.path(), c);
  const ValidationSummary back = read_validation_summary(dir / "validation.json");
  const nlohmann::json summary = to_json(validation_summary(c));
  EXPECT_EQ(to_json(back).dump(2), summary.dump(2));
  // The file holds the summary's keys as written (its `base` adds the base's run lists).
  const nlohmann::json file = nlohmann::json::parse(testing::read_file(dir / "validation.json"));
  for (const auto& item : summary.items()) {
    if (item.key() == "base") continue;
    EXPECT_EQ(file[item.key()], item.value()) << item.key();
  }
  for (const auto& item : summary["base"].items()) EXPECT_EQ(file["base"][item.key()], item.value()) << item.key();
  EXPECT_EQ(back.base_gains_file, "paper");
  EXPECT_EQ(back.verdict.gains.failures, c.gains.failures.size());
}

TEST(Validation, ThePlansBatchesAreLaneGroupsOfOneScenarioInTheOrderOfTheirFirstRecord) {
  // 20 runs of each set over three scenarios: both sets' runs of a scenario share batches.
  const JobSpec job = known_failures_job();
  for (const LaneTarget target : {LaneTarget::Auto, LaneTarget::Off}) {
    set_lane_target(target);
    const ValidationPlan plan(job, untuned_pc(), options(20, 1), true);
    std::vector<int> seen(plan.records(), 0);
    std::size_t previous_first = 0;
    for (std::size_t b = 0; b < plan.batches(); ++b) {
      const std::vector<std::size_t>& batch = plan.batch(b);
      ASSERT_FALSE(batch.empty());
      EXPECT_LE(batch.size(), static_cast<std::size_t>(kLaneWidth));
      if (target == LaneTarget::Off) {
        EXPECT_EQ(batch.size(), 1u);
      }
      if (b > 0) {
        EXPECT_GT(batch.front(), previous_first);
      }
      previous_first = batch.front();
      for (std::size_t k : batch) {
        ++seen[k];
        EXPECT_EQ((k % 20) % 3, (batch.front() % 20) % 3) << "one scenario to a batch";
      }
    }
    EXPECT_EQ(seen, std::vector<int>(plan.records(), 1));
    // With the lanes: scenario 0 has 7 runs of each set, so 8 + 6 records.
    if (target == LaneTarget::Auto) {
      EXPECT_EQ(plan.batch(0), (std::vector<std::size_t>{0, 3, 6, 9, 12, 15, 18, 20}));
    }
  }
  set_lane_target(LaneTarget::Auto);
}

TEST(Validation, ReproduceCommandQuotesPathsTheShellWouldSplit) {
  EXPECT_EQ(reproduce_command("my jobs/a.toml", "it's.json", 4, 10, 7),
            "quadtune simulate --job 'my jobs/a.toml' --gains 'it'\\''s.json' --validation-run 4 "
            "--validation-runs 10 --validation-seed 7");
}

}  // namespace
}  // namespace quadtune
