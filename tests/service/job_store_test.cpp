#include "service/job_store.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "service/sqlite_db.hpp"
#include "service/state_dir.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using quadtune::CancelOutcome;
using quadtune::JobRecord;
using quadtune::JobStatus;
using quadtune::JobStore;
using quadtune::JobStoreError;
using quadtune::JobStoreLocked;
using quadtune::JobStoreOptions;
using ::testing::HasSubstr;

namespace {

using quadtune::testing::read_file;

// Expects `f` to throw E and returns its message ("" and a failure if it does not).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return {};
}

class JobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { file_ = dir_ / "state" / "jobs.sqlite3"; }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(file_, fs::perms::owner_all, ec);  // so that tmp_ can remove it
  }

  // The store with a clock the test moves by hand.
  JobStore open_store(int max_attempts = 3) {
    JobStoreOptions o;
    o.max_attempts = max_attempts;
    o.clock = [this] { return now_; };
    return JobStore::open(file_, true, o);
  }

  quadtune::testing::TempDir tmp_{"job-store-test"};  // removed after TearDown
  const fs::path dir_ = tmp_.path();
  fs::path file_;
  double now_ = 1.7e9;
};

// --- names, options, state directory -----------------------------------------------------

TEST(JobStatusNames, RoundTripThroughParse) {
  for (JobStatus s : {JobStatus::Queued, JobStatus::Running, JobStatus::Done, JobStatus::Failed,
                      JobStatus::Cancelled}) {
    EXPECT_EQ(quadtune::parse_job_status(quadtune::job_status_name(s)), s);
  }
  EXPECT_EQ(quadtune::job_status_name(JobStatus::Cancelled), "cancelled");
  EXPECT_EQ(quadtune::parse_job_status("Queued"), std::nullopt);
  EXPECT_EQ(quadtune::parse_job_status(""), std::nullopt);
  EXPECT_FALSE(quadtune::is_terminal(JobStatus::Running));
  EXPECT_TRUE(quadtune::is_terminal(JobStatus::Failed));
}

TEST(JobStoreOptions, DefaultsAreValid) {
  const JobStoreOptions o;
  EXPECT_EQ(o.validate(), std::nullopt);
  EXPECT_EQ(o.max_attempts, 3);
}

TEST(JobStoreOptions, ZeroMaxAttemptsIsExplained) {
  JobStoreOptions o;
  o.max_attempts = 0;
  EXPECT_EQ(o.validate(), "job_store.max_attempts = 0: must be at least 1");
  o.max_attempts = 1;
  o.busy_timeout_ms = -5;
  EXPECT_EQ(o.validate(), "job_store.busy_timeout_ms = -5: must be at least 0");
}

// Sets or unsets environment variables for one test and restores them afterwards.
class ScopedEnv {
 public:
  void set(const char* name, const char* value) {
    save(name);
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    for (auto& [name, old] : saved_) {
      if (old) {
        setenv(name.c_str(), old->c_str(), 1);
      } else {
        unsetenv(name.c_str());
      }
    }
  }

 private:
  void save(const char* name) {
    const char* v = std::getenv(name);
    saved_.emplace_back(name, v ? std::optional<std::string>(v) : std::nullopt);
  }
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

TEST(StateDir, UsesXdgDataHomeWhenSet) {
  ScopedEnv env;
  env.set("XDG_DATA_HOME", "/data/xdg");
  env.set("HOME", "/home/pilot");
  EXPECT_EQ(quadtune::default_state_dir(), fs::path("/data/xdg/quadtune"));
  EXPECT_EQ(quadtune::job_store_path(quadtune::default_state_dir()),
            fs::path("/data/xdg/quadtune/jobs.sqlite3"));
}

TEST(StateDir, FallsBackToLocalShareUnderHome) {
  ScopedEnv env;
  env.set("HOME", "/home/pilot");
  env.set("XDG_DATA_HOME", nullptr);
  EXPECT_EQ(quadtune::default_state_dir(), fs::path("/home/pilot/.local/share/quadtune"));
  env.set("XDG_DATA_HOME", "relative/dir");  // the XDG spec says to ignore relative paths
  EXPECT_EQ(quadtune::default_state_dir(), fs::path("/home/pilot/.local/share/quadtune"));
  env.set("XDG_DATA_HOME", "");
  EXPECT_EQ(quadtune::default_state_dir(), fs::path("/home/pilot/.local/share/quadtune"));
}

TEST(StateDir, WithoutHomeOrXdgIsAnError) {
  ScopedEnv env;
  env.set("HOME", nullptr);
  env.set("XDG_DATA_HOME", nullptr);
  EXPECT_EQ(message_of<quadtune::StateDirError>([] { (void)quadtune::default_state_dir(); }),
            "cannot locate quadtune's state directory: neither XDG_DATA_HOME nor HOME is set; "
            "set one of them or give the state directory explicitly");
}

// --- submit, get, list, order ------------------------------------------------------------

TEST_F(JobStoreTest, SubmitGetAndListRoundTrip) {
  auto store = open_store();
  const std::string toml = "[tuning]\nalgorithm = \"cuckoo\"\n# é ü\n";
  const auto a = store.submit("hover-pid", toml, 2);
  now_ += 1.0;
  const auto b = store.submit("figure8-smc", "x = 1\n");
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 2);

  const auto job = store.get(a);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->id, a);
  EXPECT_EQ(job->name, "hover-pid");
  EXPECT_EQ(job->job_toml, toml);
  EXPECT_EQ(job->status, JobStatus::Queued);
  EXPECT_EQ(job->priority, 2);
  EXPECT_EQ(job->created_at, 1.7e9);
  EXPECT_EQ(job->started_at, 0.0);
  EXPECT_EQ(job->finished_at, 0.0);
  EXPECT_EQ(job->attempts, 0);
  EXPECT_EQ(job->progress_evaluations, 0);
  EXPECT_EQ(job->best_cost, std::nullopt);
  EXPECT_EQ(job->result_dir, "");
  EXPECT_EQ(job->error, "");
  EXPECT_EQ(job->worker_id, "");
  EXPECT_EQ(job->lease_expires_at, 0.0);
  EXPECT_FALSE(job->cancel_requested);

  const auto all = store.list();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, a);
  EXPECT_EQ(all[1].id, b);
  EXPECT_EQ(all[1].name, "figure8-smc");
  EXPECT_EQ(all[1].priority, 0);
  EXPECT_EQ(all[1].created_at, 1.7e9 + 1.0);

  EXPECT_EQ(store.get(99), std::nullopt);
}

TEST_F(JobStoreTest, ClaimTakesHighestPriorityThenOldest) {
  auto store = open_store();
  const auto low_old = store.submit("low-old", "", 0);
  now_ += 1;
  const auto high_old = store.submit("high-old", "", 5);
  now_ += 1;
  const auto high_new = store.submit("high-new", "", 5);
  now_ += 1;
  const auto low_new = store.submit("low-new", "", 0);
  now_ += 1;
  const auto negative = store.submit("negative", "", -1);

  std::vector<std::int64_t> order;
  while (auto job = store.claim_next("w", 60)) order.push_back(job->id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{high_old, high_new, low_old, low_new, negative}));
}

TEST_F(JobStoreTest, SameCreationTimeFallsBackToId) {
  auto store = open_store();
  for (int i = 0; i < 3; ++i) store.submit("same-time", "", 1);
  std::vector<std::int64_t> order;
  while (auto job = store.claim_next("w", 60)) order.push_back(job->id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{1, 2, 3}));
}

TEST_F(JobStoreTest, ClaimMarksRunningAndCountsTheAttempt) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  now_ += 10;
  const auto claimed = store.claim_next("worker-a", 30);
  ASSERT_TRUE(claimed.has_value());
  EXPECT_EQ(claimed->id, id);
  EXPECT_EQ(claimed->status, JobStatus::Running);
  EXPECT_EQ(claimed->attempts, 1);
  EXPECT_EQ(claimed->worker_id, "worker-a");
  EXPECT_EQ(claimed->started_at, now_);
  EXPECT_EQ(claimed->lease_expires_at, now_ + 30);

  const auto stored = store.get(id);
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->status, JobStatus::Running);
  EXPECT_EQ(stored->attempts, 1);
  EXPECT_EQ(store.claim_next("worker-b", 30), std::nullopt);  // nothing else queued
}

TEST_F(JobStoreTest, ClaimRejectsBadArguments) {
  auto store = open_store();
  EXPECT_EQ(message_of<std::invalid_argument>([&] { (void)store.claim_next("", 30); }),
            "claim_next: worker_id is empty");
  EXPECT_EQ(message_of<std::invalid_argument>([&] { (void)store.claim_next("w", 0); }),
            "claim_next: lease_seconds = 0: must be positive and finite");
}

// --- progress and finishing --------------------------------------------------------------

TEST_F(JobStoreTest, ProgressAndFinishAreRecorded) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  store.set_result_dir(id, "/runs/job-1");
  now_ += 5;
  EXPECT_TRUE(store.update_progress(id, "w", 1200, 0.75));
  auto job = store.get(id);
  EXPECT_EQ(job->progress_evaluations, 1200);
  EXPECT_EQ(job->best_cost, 0.75);
  EXPECT_EQ(job->progress_updated_at, now_);

  now_ += 5;
  EXPECT_TRUE(store.finish(id, "w", JobStatus::Done, "", ""));
  job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Done);
  EXPECT_EQ(job->finished_at, now_);
  EXPECT_EQ(job->result_dir, "/runs/job-1");  // empty result_dir keeps the one set earlier
  EXPECT_EQ(job->lease_expires_at, 0.0);
  EXPECT_EQ(job->worker_id, "w");
  EXPECT_FALSE(store.finish(id, "w", JobStatus::Failed, "", "again"));  // already finished
  EXPECT_EQ(store.get(id)->status, JobStatus::Done);
}

TEST_F(JobStoreTest, FailedFinishKeepsTheErrorAndNewResultDir) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  EXPECT_TRUE(store.finish(id, "w", JobStatus::Failed, "/runs/x", "simulation diverged"));
  const auto job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Failed);
  EXPECT_EQ(job->error, "simulation diverged");
  EXPECT_EQ(job->result_dir, "/runs/x");
}

TEST_F(JobStoreTest, FinishWithNonTerminalStatusIsRejected) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  EXPECT_EQ(message_of<std::invalid_argument>(
                [&] { (void)store.finish(id, "w", JobStatus::Queued, "", ""); }),
            "finish: status 'queued' is not done, failed or cancelled");
  EXPECT_EQ(store.get(id)->status, JobStatus::Running);
}

TEST_F(JobStoreTest, SetResultDirOfUnknownJobNamesIt) {
  auto store = open_store();
  EXPECT_EQ(message_of<JobStoreError>([&] { store.set_result_dir(7, "/x"); }),
            file_.string() + ": no job 7");
}

// --- cancel ------------------------------------------------------------------------------

TEST_F(JobStoreTest, CancellingQueuedJobCancelsItAtOnce) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  const auto r = store.request_cancel(id);
  EXPECT_EQ(r.outcome, CancelOutcome::Cancelled);
  EXPECT_EQ(r.status, JobStatus::Cancelled);
  EXPECT_EQ(r.message, "job 1 cancelled (it was queued)");
  const auto job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Cancelled);
  EXPECT_EQ(job->finished_at, now_);
  EXPECT_TRUE(store.is_cancel_requested(id));
  EXPECT_EQ(store.claim_next("w", 30), std::nullopt);
}

TEST_F(JobStoreTest, CancellingRunningJobAsksItsWorkerToStop) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  EXPECT_FALSE(store.is_cancel_requested(id));

  const auto r = store.request_cancel(id);
  EXPECT_EQ(r.outcome, CancelOutcome::StopRequested);
  EXPECT_EQ(r.status, JobStatus::Running);
  EXPECT_EQ(r.message, "job 1 is running on worker w; it will stop after its current batch");
  EXPECT_EQ(store.get(id)->status, JobStatus::Running);
  EXPECT_TRUE(store.is_cancel_requested(id));
  EXPECT_EQ(store.request_cancel(id).message,
            "job 1 is running on worker w; cancellation was already requested");

  EXPECT_TRUE(store.finish(id, "w", JobStatus::Cancelled, "", ""));
  EXPECT_EQ(store.get(id)->status, JobStatus::Cancelled);
}

TEST_F(JobStoreTest, CancellingFinishedOrUnknownJobSaysSo) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  ASSERT_TRUE(store.finish(id, "w", JobStatus::Done, "", ""));
  const auto done = store.request_cancel(id);
  EXPECT_EQ(done.outcome, CancelOutcome::AlreadyFinished);
  EXPECT_EQ(done.status, JobStatus::Done);
  EXPECT_EQ(done.message, "job 1 has already finished (done)");
  EXPECT_EQ(store.get(id)->status, JobStatus::Done);

  const auto unknown = store.request_cancel(42);
  EXPECT_EQ(unknown.outcome, CancelOutcome::NoSuchJob);
  EXPECT_EQ(unknown.status, std::nullopt);
  EXPECT_EQ(unknown.message, "no job 42");
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)store.is_cancel_requested(42); }),
            file_.string() + ": no job 42");
}

// --- leases ------------------------------------------------------------------------------

TEST_F(JobStoreTest, ExpiredLeaseIsRequeuedAndClaimedByAnotherWorker) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("old", 30));
  ASSERT_TRUE(store.update_progress(id, "old", 100, 2.0));

  now_ += 30;  // exactly at expiry the lease still holds
  EXPECT_EQ(store.claim_next("new", 30), std::nullopt);
  now_ += 0.5;
  const auto job = store.claim_next("new", 30);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->id, id);
  EXPECT_EQ(job->worker_id, "new");
  EXPECT_EQ(job->attempts, 2);
  EXPECT_EQ(job->progress_evaluations, 0);  // the new run starts over
  EXPECT_EQ(job->best_cost, std::nullopt);
  EXPECT_EQ(job->error, "lease of worker old expired (attempt 1 of 3); re-queued");
}

TEST_F(JobStoreTest, StaleWorkerIsRefusedAndCannotOverwriteTheNewOwner) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("old", 30));
  now_ += 31;
  ASSERT_TRUE(store.claim_next("new", 30));
  ASSERT_TRUE(store.update_progress(id, "new", 50, 1.5));

  EXPECT_FALSE(store.renew_lease(id, "old", 30));
  EXPECT_FALSE(store.update_progress(id, "old", 999, 0.1));
  EXPECT_FALSE(store.finish(id, "old", JobStatus::Done, "/runs/old", ""));
  EXPECT_FALSE(store.requeue(id, "old"));

  const auto job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Running);
  EXPECT_EQ(job->worker_id, "new");
  EXPECT_EQ(job->progress_evaluations, 50);
  EXPECT_EQ(job->best_cost, 1.5);
  EXPECT_EQ(job->result_dir, "");
  EXPECT_EQ(job->lease_expires_at, now_ + 30);
  EXPECT_EQ(job->attempts, 2);
  EXPECT_TRUE(store.finish(id, "new", JobStatus::Done, "/runs/new", ""));
}

TEST_F(JobStoreTest, RenewedLeaseKeepsTheJob) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  for (int beat = 0; beat < 5; ++beat) {
    now_ += 20;
    ASSERT_TRUE(store.renew_lease(id, "w", 30));
    EXPECT_EQ(store.claim_next("other", 30), std::nullopt);
  }
  EXPECT_EQ(store.get(id)->lease_expires_at, now_ + 30);
  EXPECT_EQ(store.get(id)->attempts, 1);
}

TEST_F(JobStoreTest, OwnerMayRenewAnExpiredLeaseNobodyHasTakenBack) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  now_ += 100;  // e.g. the machine was suspended
  EXPECT_TRUE(store.renew_lease(id, "w", 30));
  EXPECT_EQ(store.claim_next("other", 30), std::nullopt);
}

TEST_F(JobStoreTest, LeaseExpiringMaxAttemptsTimesFailsTheJob) {
  auto store = open_store(3);
  const auto id = store.submit("job", "");
  const auto other = store.submit("later", "", -1);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const auto job = store.claim_next("w" + std::to_string(attempt), 30);
    ASSERT_TRUE(job.has_value());
    ASSERT_EQ(job->id, id);
    ASSERT_EQ(job->attempts, attempt);
    now_ += 31;
  }
  EXPECT_EQ(store.requeue_expired_leases(), 1);
  const auto job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Failed);
  EXPECT_EQ(job->error, "lease expired 3 times (worker died?); last worker: w3");
  EXPECT_EQ(job->finished_at, now_);
  EXPECT_EQ(job->attempts, 3);
  const auto next = store.claim_next("w4", 30);
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ(next->id, other);
}

TEST_F(JobStoreTest, ExpiredLeaseOfJobAskedToCancelCancelsIt) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  store.request_cancel(id);
  now_ += 31;
  EXPECT_EQ(store.claim_next("other", 30), std::nullopt);
  const auto job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Cancelled);
  EXPECT_EQ(job->error, "cancelled; worker w stopped renewing its lease before confirming");
}

TEST_F(JobStoreTest, CleanRequeueDoesNotCountAsAnAttempt) {
  auto store = open_store(1);  // a counted attempt would leave no second chance
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  ASSERT_TRUE(store.update_progress(id, "w", 10, 3.0));
  EXPECT_TRUE(store.requeue(id, "w"));
  auto job = store.get(id);
  EXPECT_EQ(job->status, JobStatus::Queued);
  EXPECT_EQ(job->attempts, 0);
  EXPECT_EQ(job->worker_id, "");
  EXPECT_EQ(job->lease_expires_at, 0.0);
  EXPECT_EQ(job->progress_evaluations, 0);
  EXPECT_FALSE(store.requeue(id, "w"));  // no longer running

  const auto again = store.claim_next("w2", 30);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->attempts, 1);
}

TEST_F(JobStoreTest, RequeueAfterCancelRequestCancels) {
  auto store = open_store();
  const auto id = store.submit("job", "");
  ASSERT_TRUE(store.claim_next("w", 30));
  store.request_cancel(id);
  EXPECT_TRUE(store.requeue(id, "w"));
  EXPECT_EQ(store.get(id)->status, JobStatus::Cancelled);
  EXPECT_EQ(store.claim_next("w", 30), std::nullopt);
}

// --- files and errors --------------------------------------------------------------------

TEST_F(JobStoreTest, MissingDirectoryIsCreated) {
  EXPECT_FALSE(fs::exists(file_.parent_path()));
  auto store = open_store();
  EXPECT_TRUE(fs::exists(file_));
  EXPECT_EQ(store.path(), file_);
}

TEST_F(JobStoreTest, MissingStoreWithoutCreateIsAnError) {
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)JobStore::open(file_, false); }),
            file_.string() + ": no job store here (nothing has been submitted yet)");
  EXPECT_FALSE(fs::exists(file_.parent_path()));
}

TEST_F(JobStoreTest, InvalidOptionsAreRejected) {
  JobStoreOptions o;
  o.max_attempts = 0;
  EXPECT_EQ(message_of<std::invalid_argument>([&] { (void)JobStore::open(file_, true, o); }),
            "job_store.max_attempts = 0: must be at least 1");
}

TEST_F(JobStoreTest, GarbageFileIsNotAJobStoreAndIsLeftAlone) {
  fs::create_directories(file_.parent_path());
  {
    std::ofstream out(file_, std::ios::binary);
    for (int i = 0; i < 100; ++i) out << "these are someone's notes, not a database\n";
  }
  const std::string before = read_file(file_);
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)JobStore::open(file_); }),
            file_.string() + ": not a quadtune job store (file is not a database)");
  EXPECT_EQ(read_file(file_), before);
}

TEST_F(JobStoreTest, OtherSqliteDatabaseIsNotAJobStore) {
  fs::create_directories(file_.parent_path());
  {
    auto db = quadtune::sqlite::Db::open(file_);
    db.exec("CREATE TABLE recipes (name TEXT)");
  }
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)JobStore::open(file_); }),
            file_.string() + ": not a quadtune job store (an SQLite database of another kind)");
}

TEST_F(JobStoreTest, NewerSchemaVersionIsRefused) {
  { open_store().submit("job", ""); }
  {
    auto db = quadtune::sqlite::Db::open(file_);
    db.exec("PRAGMA user_version = 99");
  }
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)JobStore::open(file_); }),
            file_.string() +
                ": the job store has schema version 99, newer than this quadtune understands "
                "(1); use a newer quadtune");
}

TEST_F(JobStoreTest, LockedStoreSaysTryAgainAndLosesNothing) {
  {
    auto store = open_store();
    store.submit("job", "");
  }
  JobStoreOptions o;
  o.busy_timeout_ms = 50;
  auto store = JobStore::open(file_, true, o);

  auto holder = quadtune::sqlite::Db::open(file_);
  auto hold = std::make_unique<quadtune::sqlite::Transaction>(
      holder, quadtune::sqlite::TransactionMode::Exclusive);
  const std::string locked =
      file_.string() + ": the job store is locked by another process; try again";
  EXPECT_EQ(message_of<JobStoreLocked>([&] { store.submit("second", ""); }), locked);
  EXPECT_EQ(message_of<JobStoreLocked>([&] { (void)store.claim_next("w", 30); }), locked);
  EXPECT_EQ(store.list().size(), 1u);  // readers are not blocked in WAL mode
  hold.reset();

  EXPECT_EQ(store.submit("second", ""), 2);
  const auto job = store.claim_next("w", 30);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->id, 1);
}

TEST_F(JobStoreTest, UnreadableFileIsReported) {
  if (geteuid() == 0) GTEST_SKIP() << "root ignores file permissions";
  { open_store().submit("job", ""); }
  fs::permissions(file_, fs::perms::none);
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)JobStore::open(file_); }),
            file_.string() +
                ": cannot open the job store: unable to open database file (Permission denied)");
}

TEST_F(JobStoreTest, ReadOnlyFileIsReported) {
  if (geteuid() == 0) GTEST_SKIP() << "root ignores file permissions";
  { open_store().submit("job", ""); }
  fs::permissions(file_, fs::perms::owner_read);
  EXPECT_EQ(message_of<JobStoreError>([&] { (void)JobStore::open(file_); }),
            file_.string() + ": the job store is read-only (no write permission on the file?)");
}

TEST_F(JobStoreTest, ReopeningKeepsEveryJob) {
  {
    auto store = open_store();
    for (int i = 0; i < 10; ++i) {
      store.submit("job-" + std::to_string(i), "n = " + std::to_string(i), i % 3);
    }
    const auto first = store.claim_next("w", 30);
    ASSERT_TRUE(first.has_value());
    ASSERT_TRUE(store.finish(first->id, "w", JobStatus::Done, "/runs/1", ""));
    ASSERT_TRUE(store.claim_next("w", 30));
  }
  auto store = open_store();
  const auto jobs = store.list();
  ASSERT_EQ(jobs.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(jobs[i].name, "job-" + std::to_string(i));
    EXPECT_EQ(jobs[i].job_toml, "n = " + std::to_string(i));
  }
  EXPECT_EQ(jobs[0].status, JobStatus::Queued);  // priority 0: not claimed
  const auto by_status = [&](JobStatus s) {
    return std::count_if(jobs.begin(), jobs.end(),
                         [&](const JobRecord& j) { return j.status == s; });
  };
  EXPECT_EQ(by_status(JobStatus::Done), 1);
  EXPECT_EQ(by_status(JobStatus::Running), 1);
  EXPECT_EQ(by_status(JobStatus::Queued), 8);
  EXPECT_EQ(store.submit("next", ""), 11);
}

TEST_F(JobStoreTest, StoreIsInWalMode) {
  auto store = open_store();
  store.submit("job", "");
  auto db = quadtune::sqlite::Db::open(file_, quadtune::sqlite::OpenMode::ReadWrite);
  auto q = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_text(0), "wal");
  EXPECT_TRUE(fs::exists(file_.string() + "-wal"));
  auto v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int(0), JobStore::kSchemaVersion);
}

// --- concurrency -------------------------------------------------------------------------

TEST_F(JobStoreTest, ForkedWorkersClaimEveryJobExactlyOnce) {
  constexpr int kJobs = 5;
  constexpr int kWorkers = 3;
  {
    auto store = JobStore::open(file_);
    for (int i = 0; i < kJobs; ++i) store.submit("job", "");
  }  // no connection may cross fork()

  int gate[2];
  ASSERT_EQ(pipe(gate), 0);
  std::vector<pid_t> children;
  for (int w = 0; w < kWorkers; ++w) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      close(gate[1]);
      char c;
      (void)!read(gate[0], &c, 1);  // returns 0 once the parent closes: all start together
      int code = 0;
      try {
        auto store = JobStore::open(file_);
        const std::string me = "child-" + std::to_string(w);
        std::ofstream out(dir_ / ("claims-" + std::to_string(w)));
        while (auto job = store.claim_next(me, 60)) {
          out << job->id << "\n" << std::flush;
          usleep(2000);  // let the others in
          if (!store.finish(job->id, me, JobStatus::Done, "", "")) code = 4;
        }
      } catch (const std::exception& e) {
        std::ofstream(dir_ / ("error-" + std::to_string(w))) << e.what();
        code = 3;
      }
      _exit(code);
    }
    children.push_back(pid);
  }
  close(gate[0]);
  close(gate[1]);

  for (int w = 0; w < kWorkers; ++w) {
    int status = 0;
    ASSERT_EQ(waitpid(children[w], &status, 0), children[w]);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << read_file(dir_ / ("error-" + std::to_string(w)));
  }
  std::multiset<std::int64_t> claimed;
  for (int w = 0; w < kWorkers; ++w) {
    std::ifstream in(dir_ / ("claims-" + std::to_string(w)));
    for (std::int64_t id; in >> id;) claimed.insert(id);
  }
  EXPECT_EQ(claimed, (std::multiset<std::int64_t>{1, 2, 3, 4, 5}));

  auto store = JobStore::open(file_);
  for (const auto& job : store.list()) {
    EXPECT_EQ(job.status, JobStatus::Done);
    EXPECT_EQ(job.attempts, 1);
  }
}

TEST_F(JobStoreTest, ThreadsWithOwnConnectionsClaimEveryJobExactlyOnce) {
  constexpr int kJobs = 40;
  {
    auto store = JobStore::open(file_);
    for (int i = 0; i < kJobs; ++i) store.submit("job", "", i % 4);
  }
  std::mutex m;
  std::multiset<std::int64_t> claimed;
  std::vector<std::string> errors;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        auto store = JobStore::open(file_);
        const std::string me = "thread-" + std::to_string(t);
        while (auto job = store.claim_next(me, 60)) {
          {
            std::lock_guard lock(m);
            claimed.insert(job->id);
          }
          if (!store.finish(job->id, me, JobStatus::Done, "", "")) {
            std::lock_guard lock(m);
            errors.push_back(me + " lost job " + std::to_string(job->id));
          }
        }
      } catch (const std::exception& e) {
        std::lock_guard lock(m);
        errors.emplace_back(e.what());
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_THAT(errors, ::testing::IsEmpty());
  std::multiset<std::int64_t> expected;
  for (int i = 1; i <= kJobs; ++i) expected.insert(i);
  EXPECT_EQ(claimed, expected);
}

}  // namespace
