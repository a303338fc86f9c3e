// The evaluation seam: a batch is candidates x scenario cases, a back-end writes each outcome
// by index, the objective aggregates in case order; replay and logging are decorators; the
// history has one type and one reader.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "core/simd/lane_batch.hpp"
#include "job_builder.hpp"
#include "test_support.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/logged_objective.hpp"
#include "tuner/evaluation/replay_objective.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/jobs/run_history.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace quadtune {
namespace {

// WC with two free gains on a nominal and a perturbed scenario, the second weighted 3.
JobSpec two_scenario_job() {
  return testing::JobBuilder()
      .name("seam")
      .controller("wc")
      .free({"kpx", "kdx"})
      .task("p2p")
      .traj("T")
      .scenario("nominal")
      .scenario("perturbed", [](Scenario& s) { s.seed = 3; }).weight(3)
      .max_evaluations(100)
      .spec("seam.toml");
}

std::vector<Eigen::VectorXd> points(int n, int dim) {
  std::vector<Eigen::VectorXd> p;
  for (int i = 0; i < n; ++i) p.push_back(Eigen::VectorXd::Constant(dim, 0.3 + 0.1 * i));
  return p;
}

/// Records what it was asked and writes cost = 10 c + s, so indexing is visible.
class FakeBackend final : public SimulationBackend {
 public:
  explicit FakeBackend(std::atomic<long>& pairs) : pairs_(pairs) {}
  void run(std::span<const Candidate> cand, std::span<const ScenarioCase> cases,
           std::span<RunOutcome> out) override {
    EXPECT_EQ(out.size(), cand.size() * cases.size());
    for (size_t c = 0; c < cand.size(); ++c)
      for (size_t s = 0; s < cases.size(); ++s) {
        EXPECT_TRUE(cand[c].controller.has_value());
        out[c * cases.size() + s].cost = 10.0 * static_cast<double>(c) + static_cast<double>(s);
        out[c * cases.size() + s].simulated = true;
        ++pairs_;
      }
  }
  int threads() const override { return 1; }
  const char* name() const override { return "fake"; }

 private:
  std::atomic<long>& pairs_;
};

TEST(TuningObjective, AggregatesWhatTheBackendWroteByIndexAsTheWeightedMean) {
  const JobSpec job = two_scenario_job();
  std::atomic<long> pairs{0};
  TuningObjective obj(job, std::make_unique<FakeBackend>(pairs));
  std::vector<double> costs;
  obj.evaluate(points(3, 2), costs);
  EXPECT_EQ(pairs.load(), 6);
  ASSERT_EQ(costs.size(), 3u);
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(costs[static_cast<size_t>(c)], (1.0 * (10 * c) + 3.0 * (10 * c + 1)) / 4.0);
  EXPECT_EQ(obj.simulations(), 6);
}

TEST(TuningObjective, TheCostIsTheWeightedMeanOfTheRunsObjectives) {
  const JobSpec job = two_scenario_job();
  TuningObjective obj(job, 1);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(2, 0.5);
  std::vector<double> costs;
  obj.evaluate({u}, costs);
  const auto runs = obj.summaries_of_params(job.space.to_params(u));
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(costs[0], (1.0 * runs[0].objective + 3.0 * runs[1].objective) / 4.0);
  EXPECT_EQ(costs[0], obj.cost_of_params(job.space.to_params(u)));
}

TEST(TuningObjective, GivesTheSameBitsOnOneAndTwoThreads) {
  const JobSpec job = two_scenario_job();
  TuningObjective one(job, 1), two(job, 2);
  std::vector<double> a, b;
  one.evaluate(points(4, 2), a);
  two.evaluate(points(4, 2), b);
  EXPECT_EQ(a, b);
}

TEST(TuningObjective, TheLanesGiveTheScalarBitsForMoreCandidatesThanALaneBatchHolds) {
  // 19 points x 2 scenarios: two setups, several lane batches per setup and a partial one
  // each (docs/model.md#simulations-in-lanes). Wide points make some candidates diverge.
  const JobSpec job = two_scenario_job();
  std::vector<Eigen::VectorXd> p;
  for (int i = 0; i < 19; ++i) p.push_back(Eigen::VectorXd::Constant(2, 0.05 * i));
  std::vector<double> scalar, lanes;
  set_lane_target(LaneTarget::Off);
  TuningObjective(job, 2).evaluate(p, scalar);
  set_lane_target(LaneTarget::Auto);
  TuningObjective(job, 2).evaluate(p, lanes);
  set_lane_target(LaneTarget::Off);
  EXPECT_EQ(lanes, scalar);
}

TEST(RunPair, ACandidateWithoutAControllerGetsTheFailurePenalty) {
  const JobSpec job = two_scenario_job();
  const SimSetup setup = job.scenarios[0].scenario.setup();
  Candidate broken;
  broken.error = "pc.kp_x = -1: must be a finite number >= 0";
  const RunOutcome o = run_pair(broken, ScenarioCase{&setup, job.scenarios[0].scenario.sample()});
  EXPECT_TRUE(o.failed);
  EXPECT_EQ(o.cost, failure_penalty(setup.divergence));
}

TEST(RunHistory, RoundTripsEveryRowExactly) {
  testing::TempDir dir("history");
  {
    HistoryWriter w(dir / "history.csv");
    w.append({1, 0, 10, 44.093824798245848, 49.139421218769982, 0.322});
    w.append({2, 1, 20, 0.1 + 0.2, 1e300, 12.5});
  }
  const auto rows = read_history(dir / "history.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].best, 0.1 + 0.2);
  EXPECT_EQ(rows[1].median, 1e300);
  EXPECT_EQ(rows[0].evaluations, 10);
  EXPECT_EQ(rows[1].generation, 1);
}

TEST(RunHistory, NamesTheFileAndLineOfAMalformedRow) {
  testing::TempDir dir("history-bad");
  testing::write_file(dir / "history.csv",
                      "batch,generation,evaluations,best,median,elapsed_s\n1,0,10,4,4,0\n2,1,x\n");
  try {
    (void)read_history(dir / "history.csv");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("history.csv:3"), std::string::npos) << e.what();
  }
}

TEST(ReplayObjective, AnswersLoggedBatchesThenEvaluatesLiveAndLogs) {
  testing::TempDir dir("replay");
  long live_calls = 0;
  BatchObjective live = [&](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) {
    ++live_calls;
    c.assign(p.size(), 0.0);
    for (size_t i = 0; i < p.size(); ++i) c[i] = p[i].sum();
  };
  const auto batch1 = points(2, 3), batch2 = points(3, 3);
  {
    EvaluationLog log(dir.path(), false);
    LoggedObjective logged(log, live, 0.0);
    ReplayObjective replay(log.replay(), logged, dir.path());
    std::vector<double> c;
    replay(batch1, c);
    EXPECT_FALSE(replay.last_replayed());
    log.checkpoint({});
  }
  EXPECT_EQ(live_calls, 1);
  EvaluationLog log(dir.path(), true);
  ASSERT_EQ(log.replay().size(), 1u);
  LoggedObjective logged(log, live, log.replay().back().elapsed_s);
  ReplayObjective replay(log.replay(), logged, dir.path());
  std::vector<double> c;
  replay(batch1, c);
  EXPECT_TRUE(replay.last_replayed());
  EXPECT_EQ(live_calls, 1);
  EXPECT_EQ(c[1], batch1[1].sum());
  replay(batch2, c);
  EXPECT_FALSE(replay.last_replayed());
  EXPECT_EQ(live_calls, 2);
  EXPECT_EQ(logged.live_evaluations(), 3);
}

TEST(ReplayObjective, RefusesALogThatAskedForOtherPoints) {
  testing::TempDir dir("replay-mismatch");
  BatchObjective live = [](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) {
    c.assign(p.size(), 1.0);
  };
  {
    EvaluationLog log(dir.path(), false);
    LoggedObjective logged(log, live, 0.0);
    ReplayObjective replay(log.replay(), logged, dir.path());
    std::vector<double> c;
    replay(points(2, 3), c);
    log.checkpoint({});
  }
  EvaluationLog log(dir.path(), true);
  LoggedObjective logged(log, live, 0.0);
  ReplayObjective replay(log.replay(), logged, dir.path());
  std::vector<double> c;
  EXPECT_THROW(replay(points(2, 4), c), TuneError);
}

TEST(RunDirectory, NeverOverwritesARunAndResumesOnlyTheSameJob) {
  testing::TempDir dir("rundir");
  const auto out = dir / "run";
  const RunDirectory d = RunDirectory::start(out, "job A");
  EXPECT_EQ(testing::read_file(d.job_file()), "job A");
  EXPECT_THROW(RunDirectory::start(out, "job A"), TuneError);
  EXPECT_THROW(RunDirectory::resume(out, "job A"), TuneError);  // no checkpoint yet
  { EvaluationLog log(out, false); log.checkpoint({}); }
  EXPECT_THROW(RunDirectory::resume(out, "job B"), TuneError);
  EXPECT_NO_THROW(RunDirectory::resume(out, "job A"));
  d.write_best({{"cost", 1.0}});
  EXPECT_THROW(RunDirectory::resume(out, "job A"), TuneError);
  EXPECT_EQ(read_best_json(out).at("cost").get<double>(), 1.0);
}

}  // namespace
}  // namespace quadtune
