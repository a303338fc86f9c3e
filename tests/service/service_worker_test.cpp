// run_worker in-process: how each way a job can end is recorded in the store, and that a
// stopped job resumes to the uninterrupted result.
#include "service/worker.hpp"

#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "service/job_store.hpp"
#include "service/sqlite_db.hpp"
#include "service/state_dir.hpp"
#include "job_builder.hpp"
#include "test_support.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/tune_run.hpp"

namespace fs = std::filesystem;
using quadtune::JobRecord;
using quadtune::JobStatus;
using quadtune::JobStore;
using quadtune::WorkerMode;
using quadtune::WorkerOptions;
using quadtune::WorkerSummary;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string job_text(const std::string& name, int generations) {
  return quadtune::testing::JobBuilder()
      .name(name)
      .seed(5)
      .task("p2p")
      .traj("T")
      .profile("paper")
      .algorithm("csa")
      .nests(5)
      .max_generations(generations)
      .toml();
}

class WorkerTest : public ::testing::Test {
 protected:

  fs::path state() const { return dir_ / "state"; }
  // The store and the workers share a clock the test moves by hand, so no lease test waits.
  JobStore store() {
    quadtune::JobStoreOptions so;
    so.clock = clock();
    return JobStore::open(quadtune::job_store_path(state()), true, so);
  }
  std::function<double()> clock() {
    return [this] { return now_.load(); };
  }
  void advance(double seconds) { now_.store(now_.load() + seconds); }

  WorkerOptions options() {
    WorkerOptions o;
    o.state_dir = state();
    o.threads = 1;
    o.worker_id = "test-worker";
    o.clock = clock();
    o.log = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(log_mutex_);
      log_ += line + "\n";
    };
    return o;
  }

  std::string log() {
    std::lock_guard<std::mutex> lock(log_mutex_);
    return log_;
  }

  std::atomic<double> now_{1.0e9};  ///< Unix time [s]
  quadtune::testing::TempDir tmp_{"worker-test"};
  const fs::path dir_ = tmp_.path();
  std::mutex log_mutex_;
  std::string log_;
};

TEST(WorkerOptions, DefaultsAreValid) { EXPECT_EQ(WorkerOptions{}.validate(), std::nullopt); }

TEST(WorkerOptions, BadValuesAreExplained) {
  WorkerOptions o;
  o.lease_s = 0;
  EXPECT_EQ(o.validate(), "worker.lease_s = 0: must be positive");
  o = WorkerOptions{};
  o.threads = -1;
  EXPECT_EQ(o.validate(), "worker.threads = -1: must be at least 0 (0 = all cores)");
  o = WorkerOptions{};
  o.max_attempts = 0;
  EXPECT_EQ(o.validate(), "job_store.max_attempts = 0: must be at least 1");
}

TEST(JobRunDir, IsIdDashNameWithUnsafeCharactersReplaced) {
  EXPECT_EQ(quadtune::job_run_dir("/s", 7, "pc-p2p.v1_a"), fs::path("/s/runs/7-pc-p2p.v1_a"));
  EXPECT_EQ(quadtune::job_run_dir("/s", 12, "../my job"), fs::path("/s/runs/12-.._my_job"));
}

TEST_F(WorkerTest, JobThatCannotBeParsedFailsAndTheNextJobStillRuns) {
  {
    auto s = store();
    s.submit("broken", "name = [", 5);
    s.submit("fine", job_text("fine", 1), 0);
  }
  const WorkerSummary r = quadtune::run_worker(options());
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.done, 1);
  EXPECT_FALSE(r.stopped);
  auto s = store();
  const JobRecord broken = *s.get(1);
  EXPECT_EQ(broken.status, JobStatus::Failed);
  EXPECT_THAT(broken.error, StartsWith("job 1:1:"));
  EXPECT_THAT(broken.error, HasSubstr("TOML syntax error"));
  EXPECT_EQ(s.get(2)->status, JobStatus::Done);
  EXPECT_THAT(log(), HasSubstr("worker test-worker: exiting: 1 done, 1 failed"));
}

TEST_F(WorkerTest, OnceRunsOnlyTheHighestPriorityJob) {
  {
    auto s = store();
    s.submit("low", job_text("low", 1), 0);
    s.submit("high", job_text("high", 1), 9);
  }
  WorkerOptions o = options();
  o.mode = WorkerMode::Once;
  EXPECT_EQ(quadtune::run_worker(o).done, 1);
  auto s = store();
  EXPECT_EQ(s.get(1)->status, JobStatus::Queued);
  EXPECT_EQ(s.get(2)->status, JobStatus::Done);
  EXPECT_EQ(s.get(2)->result_dir, (state() / "runs" / "2-high").string());
}

TEST_F(WorkerTest, StoppedJobIsRequeuedAndResumesToTheUninterruptedResult) {
  const std::string text = job_text("resumable", 4);
  store().submit("resumable", text, 0);

  WorkerOptions o = options();
  int polls = 0;
  o.should_stop = [&polls] { return ++polls > 4; };  // the loop's look, then three batches
  const WorkerSummary stopped = quadtune::run_worker(o);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_EQ(stopped.requeued, 1);
  const fs::path out = state() / "runs" / "1-resumable";
  {
    const JobRecord j = *store().get(1);
    EXPECT_EQ(j.status, JobStatus::Queued);
    EXPECT_EQ(j.attempts, 0);  // a clean stop gives its attempt back
    EXPECT_TRUE(fs::exists(out / "checkpoint.json"));
    EXPECT_FALSE(fs::exists(out / "best.json"));
  }

  const WorkerSummary resumed = quadtune::run_worker(options());
  EXPECT_EQ(resumed.done, 1);
  EXPECT_THAT(log(), HasSubstr("job 1 'resumable': resuming from the checkpoint in " +
                               out.string()));
  EXPECT_EQ(read_json(out / "summary.json").at("replayed_batches"), 3);
  const JobRecord j = *store().get(1);
  EXPECT_EQ(j.status, JobStatus::Done);
  EXPECT_EQ(j.attempts, 1);

  quadtune::TuneOptions t;
  t.threads = 1;
  t.out = dir_ / "straight";
  t.log_to_file = false;
  const auto job = quadtune::parse_job_text(text, "straight", dir_);
  const quadtune::TuneResult straight = quadtune::run_tuning_job(job, text, t);
  const auto best = read_json(out / "best.json");
  EXPECT_EQ(best.at("cost").get<double>(), straight.optimizer.best_cost);
  EXPECT_EQ(best.at("gains"), read_json(dir_ / "straight" / "best.json").at("gains"));
  EXPECT_EQ(j.best_cost, straight.optimizer.best_cost);
  EXPECT_EQ(j.progress_evaluations, straight.optimizer.evaluations);
}

TEST_F(WorkerTest, RunThatFinishedBeforeItsWorkerDiedIsMarkedDoneWithoutRunningAgain) {
  {
    auto s = store();
    s.submit("finished", job_text("finished", 1), 0);
    ASSERT_TRUE(s.claim_next("dead-worker", 30.0).has_value());
  }
  const fs::path out = quadtune::job_run_dir(state(), 1, "finished");
  fs::create_directories(out);
  std::ofstream(out / "best.json") << R"({"cost": 1.25, "evaluations": 15})";
  WorkerOptions once = options();
  once.mode = WorkerMode::Once;
  advance(29.0);
  EXPECT_EQ(quadtune::run_worker(once).jobs(), 0);  // still the dead worker's
  advance(2.0);  // the dead worker's lease ends

  EXPECT_EQ(quadtune::run_worker(options()).done, 1);
  const JobRecord j = *store().get(1);
  EXPECT_EQ(j.status, JobStatus::Done);
  EXPECT_EQ(j.attempts, 2);
  EXPECT_EQ(j.best_cost, 1.25);
  EXPECT_EQ(j.progress_evaluations, 15);
  EXPECT_FALSE(fs::exists(out / "tune.log"));  // not run again
}

TEST_F(WorkerTest, LostLeaseStopsTheRunAndLeavesTheJobToItsNewOwner) {
  store().submit("taken", job_text("taken", 30), 0);
  WorkerOptions o = options();
  // The test's clock does not move, so the lease never runs out; the worker learns that the
  // job was taken from the store's refusal of its next progress report (one per batch here)
  // or of its next lease renewal, whichever comes first.
  o.lease_s = 30.0;
  o.progress_interval_s = 1e-6;
  WorkerSummary summary;
  std::thread worker([&] { summary = quadtune::run_worker(o); });

  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool started = false;
  while (!started && std::chrono::steady_clock::now() < end) {
    started = store().get(1)->progress_evaluations > 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Another worker takes the job over (as claim_next would after an expired lease).
  {
    auto db = quadtune::sqlite::Db::open(quadtune::job_store_path(state()));
    db.exec("UPDATE jobs SET worker_id = 'thief', lease_expires_at = 4e9 WHERE id = 1");
  }
  worker.join();
  ASSERT_TRUE(started);
  EXPECT_EQ(summary.lost, 1);
  EXPECT_EQ(summary.done, 0);
  const JobRecord j = *store().get(1);
  EXPECT_EQ(j.status, JobStatus::Running);
  EXPECT_EQ(j.worker_id, "thief");
  EXPECT_THAT(log(), HasSubstr("job 1 'taken': no longer this worker's (lease lost)"));
}

}  // namespace
