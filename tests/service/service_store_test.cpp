// The job store's columns added for the service commands: where a job came from, and the
// run's plan and ETA; and that a store written before they existed gains them on open.
#include <stdlib.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "service/job_store.hpp"
#include "service/sqlite_db.hpp"

namespace fs = std::filesystem;
using quadtune::JobProgressReport;
using quadtune::JobSource;
using quadtune::JobStore;

namespace {

fs::path make_temp_dir(const char* stem) {
  std::string tmpl = (fs::temp_directory_path() / (std::string(stem) + "_XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

class StoreColumnsTest : public ::testing::Test {
 protected:
  void SetUp() override { file_ = make_temp_dir("quadtune_store_columns_test") / "jobs.sqlite3"; }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(file_.parent_path(), ec);
  }
  fs::path file_;
};

TEST_F(StoreColumnsTest, SubmitRemembersTheJobFileAndItsFolder) {
  auto store = JobStore::open(file_);
  const auto id = store.submit("j", "name = 'j'", 2, JobSource{"/jobs/a/j.toml", "/jobs/a"});
  const auto job = store.get(id);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->job_file, "/jobs/a/j.toml");
  EXPECT_EQ(job->base_dir, "/jobs/a");
  EXPECT_EQ(job->priority, 2);
  EXPECT_EQ(store.get(store.submit("k", ""))->base_dir, "");
}

TEST_F(StoreColumnsTest, ProgressReportKeepsPlanAndEtaUntilRequeued) {
  auto store = JobStore::open(file_);
  const auto id = store.submit("j", "");
  ASSERT_TRUE(store.claim_next("w", 30).has_value());
  ASSERT_TRUE(store.update_progress(id, "w", JobProgressReport{40, 1.5, 110, 12.0}));
  auto job = store.get(id);
  EXPECT_EQ(job->progress_evaluations, 40);
  EXPECT_EQ(job->best_cost, 1.5);
  EXPECT_EQ(job->planned_evaluations, 110);
  EXPECT_EQ(job->eta_s, 12.0);
  EXPECT_FALSE(store.update_progress(id, "other", JobProgressReport{50, 1.0, 110, 1.0}));

  ASSERT_TRUE(store.requeue(id, "w"));
  job = store.get(id);
  EXPECT_EQ(job->planned_evaluations, 0);
  EXPECT_EQ(job->eta_s, std::nullopt);
}

TEST_F(StoreColumnsTest, StoreFromBeforeTheNewColumnsGainsThemAndKeepsItsJobs) {
  {
    // Version 1 as first shipped: no job_file, base_dir, planned_evaluations, eta_s.
    auto db = quadtune::sqlite::Db::open(file_);
    db.exec(R"sql(
      PRAGMA journal_mode = WAL;
      CREATE TABLE jobs (
        id INTEGER PRIMARY KEY AUTOINCREMENT, name TEXT NOT NULL, job_toml TEXT NOT NULL,
        status TEXT NOT NULL, priority INTEGER NOT NULL DEFAULT 0, created_at REAL NOT NULL,
        started_at REAL NOT NULL DEFAULT 0, finished_at REAL NOT NULL DEFAULT 0,
        attempts INTEGER NOT NULL DEFAULT 0, progress_evaluations INTEGER NOT NULL DEFAULT 0,
        best_cost REAL, progress_updated_at REAL NOT NULL DEFAULT 0,
        result_dir TEXT NOT NULL DEFAULT '', error TEXT NOT NULL DEFAULT '',
        worker_id TEXT NOT NULL DEFAULT '', lease_expires_at REAL NOT NULL DEFAULT 0,
        cancel_requested INTEGER NOT NULL DEFAULT 0);
      INSERT INTO jobs (name, job_toml, status, created_at) VALUES ('old', 'x = 1', 'queued', 1);
      PRAGMA application_id = 1364478547;
      PRAGMA user_version = 1;
    )sql");
  }
  auto store = JobStore::open(file_);
  const auto old = store.get(1);
  ASSERT_TRUE(old.has_value());
  EXPECT_EQ(old->name, "old");
  EXPECT_EQ(old->job_toml, "x = 1");
  EXPECT_EQ(old->base_dir, "");
  EXPECT_EQ(old->planned_evaluations, 0);
  EXPECT_EQ(store.submit("new", "", 0, JobSource{"/a/b.toml", "/a"}), 2);
  EXPECT_EQ(store.get(2)->job_file, "/a/b.toml");

  auto db = quadtune::sqlite::Db::open(file_);
  auto v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int(0), 1);  // an additive change needs no new version
}

}  // namespace
