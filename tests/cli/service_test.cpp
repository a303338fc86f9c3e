// The overnight service end to end: the built quadtune binary's submit, status, cancel,
// worker and results commands on a temporary state directory, with real worker processes
// (two at once, one killed with SIGKILL, one stopped with SIGTERM).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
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

namespace fs = std::filesystem;
using quadtune::JobRecord;
using quadtune::JobStatus;
using quadtune::JobStore;
using ::testing::HasSubstr;

namespace {

using Clock = std::chrono::steady_clock;

using quadtune::testing::read_file;

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A small job: PC controller, p2p, `generations` generations of 5 nests, i.e.
// 5 + 10 * generations evaluations.
std::string job_text(const std::string& name, int generations, int seed = 3) {
  return quadtune::testing::JobBuilder()
      .name(name)
      .seed(static_cast<std::uint64_t>(seed))
      .task("p2p")
      .traj("T")
      .profile("paper")
      .algorithm("csa")
      .nests(5)
      .max_generations(generations)
      .toml();
}

// A quadtune child process with stdout and stderr in files.
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

Child spawn(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  Child c{-1, out, err};
  c.pid = fork();
  if (c.pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    std::vector<char*> argv;
    std::string bin = QUADTUNE_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return c;
}

constexpr int kTimedOut = -1000;

// The exit code; -N when killed by signal N; kTimedOut (after killing it) on timeout.
int wait_exit(pid_t pid, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (WIFSIGNALED(status)) return -WTERMSIG(status);
      return kTimedOut;
    }
    if (Clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return kTimedOut;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

struct CliResult {
  int code = kTimedOut;
  std::string out, err;
};

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { state_ = dir_ / "state"; }
  void TearDown() override {
    for (pid_t p : children_) {
      kill(p, SIGKILL);
      int s = 0;
      waitpid(p, &s, 0);
    }
  }

  fs::path write_job(const std::string& name, int generations, int seed = 3) {
    const fs::path p = dir_ / (name + ".toml");
    write_text(p, job_text(name, generations, seed));
    return p;
  }

  CliResult run(std::vector<std::string> args, double timeout_s = 50.0) {
    const std::string tag = std::to_string(runs_++);
    const Child c = spawn(args, dir_ / ("run" + tag + ".out"), dir_ / ("run" + tag + ".err"));
    CliResult r;
    r.code = wait_exit(c.pid, timeout_s);
    r.out = read_file(c.out);
    r.err = read_file(c.err);
    return r;
  }

  // quadtune CMD ... --state <state>
  CliResult cli(std::vector<std::string> args, double timeout_s = 50.0) {
    args.push_back("--state");
    args.push_back(state_.string());
    return run(std::move(args), timeout_s);
  }

  Child start_worker(const std::string& tag, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"worker", "--state", state_.string(), "--threads", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Child c = spawn(args, dir_ / (tag + ".out"), dir_ / (tag + ".err"));
    children_.push_back(c.pid);
    return c;
  }

  int finish_worker(const Child& c, double timeout_s = 50.0) {
    const int code = wait_exit(c.pid, timeout_s);
    std::erase(children_, c.pid);
    return code;
  }

  std::int64_t submit(const fs::path& job, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"submit", job.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = cli(args);
    EXPECT_EQ(r.code, 0) << r.err;
    return std::atoll(r.out.c_str());
  }

  JobStore store() { return JobStore::open(quadtune::job_store_path(state_), false); }

  JobRecord job(std::int64_t id) {
    auto j = store().get(id);
    if (!j) throw std::runtime_error("no job " + std::to_string(id));
    return *j;
  }

  // Waits until job `id` has reported progress (so its first checkpoint is written).
  bool wait_for_progress(std::int64_t id, double timeout_s = 30.0) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      const JobRecord j = job(id);
      if (j.status == JobStatus::Running && j.progress_evaluations > 0) return true;
      if (quadtune::is_terminal(j.status)) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  quadtune::testing::TempDir tmp_{"service-test"};  // removed after TearDown
  const fs::path dir_ = tmp_.path();
  fs::path state_;
  std::vector<pid_t> children_;
  int runs_ = 0;
};

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

// --- help --------------------------------------------------------------------------------

TEST_F(ServiceTest, HelpNamesEveryServiceCommand) {
  const CliResult r = run({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"submit", "status", "cancel", "worker", "results"}) {
    EXPECT_THAT(r.out, HasSubstr(c));
  }
  const CliResult w = run({"worker", "--help"});
  EXPECT_EQ(w.code, 0);
  for (const char* flag : {"--threads", "--once", "--watch", "--state", "--lease", "--poll"}) {
    EXPECT_THAT(w.out, HasSubstr(flag));
  }
}

// --- 1: two workers, five jobs -----------------------------------------------------------

TEST_F(ServiceTest, TwoWorkersRunEachOfFiveJobsExactlyOnce) {
  std::vector<std::int64_t> ids;
  for (int i = 1; i <= 5; ++i) {
    const std::string name = std::string(1, 'j').append(std::to_string(i));
    ids.push_back(submit(write_job(name, 1, i)));
  }
  EXPECT_THAT(ids, ::testing::ElementsAre(1, 2, 3, 4, 5));

  const Child a = start_worker("wa");
  const Child b = start_worker("wb");
  EXPECT_EQ(finish_worker(a), 0) << read_file(a.err);
  EXPECT_EQ(finish_worker(b), 0) << read_file(b.err);

  // Each job claimed once over both workers' logs, and each ran to done on its first attempt.
  const std::string logs = read_file(a.err) + read_file(b.err);
  std::map<std::int64_t, int> claims;
  const std::regex claimed("claimed job ([0-9]+) ");
  for (auto it = std::sregex_iterator(logs.begin(), logs.end(), claimed);
       it != std::sregex_iterator(); ++it) {
    ++claims[std::stoll((*it)[1].str())];
  }
  std::set<std::string> dirs;
  for (std::int64_t id : ids) {
    const JobRecord j = job(id);
    EXPECT_EQ(j.status, JobStatus::Done) << "job " << id << ": " << j.error;
    EXPECT_EQ(j.attempts, 1) << "job " << id;
    EXPECT_EQ(claims[id], 1) << "job " << id << "\n" << logs;
    EXPECT_EQ(fs::path(j.result_dir),
              state_ / "runs" / (std::to_string(id) + "-j" + std::to_string(id)));
    EXPECT_TRUE(fs::exists(fs::path(j.result_dir) / "best.json")) << j.result_dir;
    EXPECT_EQ(j.progress_evaluations, 15) << "job " << id;  // 5 + 2 * 5 * 1
    dirs.insert(j.result_dir);
  }
  EXPECT_EQ(dirs.size(), 5u);

  const CliResult table = cli({"status"});
  EXPECT_EQ(table.code, 0);
  EXPECT_THAT(table.out, HasSubstr("evaluations"));
  EXPECT_THAT(table.out, HasSubstr("j5"));
  EXPECT_THAT(table.out, HasSubstr("done"));

  const CliResult res = cli({"results", "2"});
  EXPECT_EQ(res.code, 0) << res.err;
  EXPECT_THAT(res.out, HasSubstr("job 2 'j2': done"));
  EXPECT_THAT(res.out, HasSubstr("best L"));
  EXPECT_THAT(res.out, HasSubstr((state_ / "runs" / "2-j2" / "best.json").string()));
  // The held-out verdict against the base gains leads `results`, `status` and `status --json`.
  const nlohmann::json v = read_json(state_ / "runs" / "2-j2" / "best.json").at("validation");
  const std::string headline = v.at("comparison").at("headline");
  EXPECT_THAT(res.out, HasSubstr("  validation   " + headline));
  EXPECT_LT(res.out.find("validation"), res.out.find("best L"));
  EXPECT_NE(cli({"status", "2"}).out.find("validation   " + headline), std::string::npos);
  const auto listed = nlohmann::ordered_json::parse(cli({"status", "--json"}).out);
  ASSERT_EQ(listed.size(), 5u);
  for (const auto& j : listed) {
    EXPECT_EQ(j.begin().key(), "validation");
    EXPECT_TRUE(j["validation"].is_object()) << "every job is done and validated";
  }
  const auto one = nlohmann::ordered_json::parse(cli({"status", "2", "--json"}).out);
  EXPECT_EQ(one.begin().key(), "validation");
  EXPECT_EQ(one["validation"]["comparison"]["verdict"], v["comparison"]["verdict"]);
  EXPECT_EQ(one["validation"]["base"]["median_L"], v["base"]["median_L"]);
  // These one-generation sets fly the perturbed held-out runs asking the rotors for more than
  // they give (as do the paper's base gains): `results --export` refuses them as `export` does.
  ASSERT_TRUE(v["comparison"]["refused"].get<bool>()) << v.dump(2);
  const CliResult csv = cli({"results", "2", "--export", "csv"});
  EXPECT_EQ(csv.code, 1) << csv.err;
  EXPECT_TRUE(csv.out.empty()) << csv.out;
  EXPECT_THAT(csv.err, HasSubstr("refused"));
  const CliResult forced = cli({"results", "2", "--export", "cpp", "--force"});
  EXPECT_EQ(forced.code, 0) << forced.err;
  EXPECT_THAT(forced.out, HasSubstr("// validation " + headline));
  EXPECT_THAT(forced.out, HasSubstr("// exported with --force"));
  const CliResult bad = cli({"results", "2", "--export", "xml"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--export = xml: expected json, csv, yaml, cpp, ros2, matlab, px4-params or px4-shell"));
}

// --- 2: SIGKILL and recovery -------------------------------------------------------------

TEST_F(ServiceTest, KilledWorkersJobIsResumedFromItsCheckpointAndEqualsAnUninterruptedRun) {
  const fs::path file = write_job("long", 6);
  const std::int64_t id = submit(file);
  const Child w = start_worker("killed", {"--lease", "2"});
  ASSERT_TRUE(wait_for_progress(id)) << read_file(w.err);
  kill(w.pid, SIGKILL);
  ASSERT_EQ(finish_worker(w), -SIGKILL);

  const JobRecord dead = job(id);
  ASSERT_EQ(dead.status, JobStatus::Running) << "the job ended before the kill; make it longer";
  const fs::path out = dead.result_dir;
  ASSERT_TRUE(fs::exists(out / "checkpoint.json"));
  EXPECT_FALSE(fs::exists(out / "best.json"));

  // The lease runs out: moved into the past in the store instead of waiting for it in real
  // time (the expiry itself is tested with an injected clock in job_store_test and
  // service_worker_test).
  quadtune::sqlite::Db::open(quadtune::job_store_path(state_))
      .exec("UPDATE jobs SET lease_expires_at = 1 WHERE id = " + std::to_string(id));
  const CliResult next = cli({"worker", "--once", "--threads", "1", "--lease", "2"});
  ASSERT_EQ(next.code, 0) << next.err;
  EXPECT_THAT(next.err, HasSubstr("resuming from the checkpoint in " + out.string()));

  const JobRecord j = job(id);
  EXPECT_EQ(j.status, JobStatus::Done) << j.error;
  EXPECT_EQ(j.attempts, 2);
  EXPECT_GT(read_json(out / "summary.json").at("replayed_batches").get<long>(), 0);

  const fs::path ref = dir_ / "uninterrupted";
  const CliResult tune = run({"tune", file.string(), "--out", ref.string(), "--threads", "1", "--quiet"});
  ASSERT_EQ(tune.code, 0) << tune.err;
  const auto resumed = read_json(out / "best.json");
  const auto straight = read_json(ref / "best.json");
  EXPECT_EQ(resumed.at("gains"), straight.at("gains"));
  EXPECT_EQ(resumed.at("cost"), straight.at("cost"));
  EXPECT_EQ(resumed.at("evaluations"), straight.at("evaluations"));
}

// --- SIGTERM: a clean stop ---------------------------------------------------------------

TEST_F(ServiceTest, SigtermCheckpointsAndRequeuesTheRunningJobWithoutUsingAnAttempt) {
  const std::int64_t id = submit(write_job("stopped", 6));
  const Child w = start_worker("term");
  ASSERT_TRUE(wait_for_progress(id)) << read_file(w.err);
  kill(w.pid, SIGTERM);
  EXPECT_EQ(finish_worker(w), 128 + SIGTERM) << read_file(w.err);

  const JobRecord j = job(id);
  EXPECT_EQ(j.status, JobStatus::Queued);
  EXPECT_EQ(j.attempts, 0);
  EXPECT_TRUE(fs::exists(fs::path(j.result_dir) / "checkpoint.json")) << j.result_dir;
  EXPECT_THAT(read_file(dir_ / "term.err"), HasSubstr("job 1 'stopped': re-queued"));
}

// --- 3: invalid job ----------------------------------------------------------------------

TEST_F(ServiceTest, InvalidJobFailsAtSubmitWithTunesMessageAndQueuesNothing) {
  submit(write_job("good", 1));
  const fs::path bad = dir_ / "bad.toml";
  std::string text = job_text("bad", 1);
  text.replace(text.find("nests = 5"), 9, "nests = 3");
  write_text(bad, text);

  const CliResult tune = run({"tune", bad.string(), "--out", (dir_ / "never").string()});
  const CliResult sub = cli({"submit", bad.string()});
  EXPECT_EQ(tune.code, 2);
  EXPECT_EQ(sub.code, 2);
  EXPECT_EQ(sub.err, tune.err);
  EXPECT_THAT(sub.err, HasSubstr("quadtune: error: " + bad.string() + ":"));
  EXPECT_THAT(sub.err, HasSubstr("optimizer.nests = 3: must be at least 5"));
  EXPECT_EQ(sub.out, "");

  const CliResult missing = cli({"submit", (dir_ / "absent.toml").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.err, HasSubstr("cannot read the job file (missing or unreadable)"));

  const auto jobs = store().list();
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].name, "good");
}

// --- 4: a corrupt or locked store --------------------------------------------------------

TEST_F(ServiceTest, GarbageStoreFileIsAClearErrorAndIsLeftAlone) {
  fs::create_directories(state_);
  const fs::path file = quadtune::job_store_path(state_);
  const std::string garbage(8192, 'x');
  write_text(file, garbage);
  const std::string expected =
      "quadtune: error: " + file.string() + ": not a quadtune job store (file is not a database)\n";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"status"}, {"status", "1"}, {"submit", write_job("j", 1).string()}, {"worker"},
           {"cancel", "1"}, {"results", "1"}}) {
    const CliResult r = cli(args);
    EXPECT_EQ(r.code, 1) << args[0] << ": " << r.err;
    EXPECT_EQ(r.err, expected) << args[0];
  }
  EXPECT_EQ(read_file(file), garbage);
}

TEST_F(ServiceTest, DamagedStoreIsAClearErrorNotACrash) {
  submit(write_job("a", 1));
  submit(write_job("b", 1));
  const fs::path file = quadtune::job_store_path(state_);
  ASSERT_FALSE(fs::exists(file.string() + "-wal") && fs::file_size(file.string() + "-wal") > 0);
  {
    // Page 2 holds the jobs table: overwrite it.
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    const std::string junk(4096, '\xff');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const CliResult r = cli({"status"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("quadtune: error: " + file.string() + ": the job store is damaged"));
  EXPECT_THAT(r.err, HasSubstr("restore it from a backup"));
}

TEST_F(ServiceTest, LockedStoreIsAClearErrorAndNoJobIsLost) {
  submit(write_job("a", 1));
  submit(write_job("b", 1));
  const fs::path file = quadtune::job_store_path(state_);

  // Another process holds the write lock (BEGIN EXCLUSIVE) until told to let go.
  int ready[2], release[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(release), 0);
  const pid_t holder = fork();
  if (holder == 0) {
    close(ready[0]);
    close(release[1]);
    auto db = quadtune::sqlite::Db::open(file);
    quadtune::sqlite::Transaction tx(db, quadtune::sqlite::TransactionMode::Exclusive);
    char c = 'r';
    if (write(ready[1], &c, 1) != 1) _exit(1);
    if (read(release[0], &c, 1) < 0) _exit(1);
    tx.rollback();
    _exit(0);
  }
  children_.push_back(holder);
  close(ready[1]);
  close(release[0]);
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);

  const CliResult sub = cli({"submit", write_job("c", 1).string()});
  EXPECT_EQ(sub.code, 75);
  EXPECT_EQ(sub.err, "quadtune: error: " + file.string() +
                         ": the job store is locked by another process; try again\n");
  const CliResult cancel = cli({"cancel", "1"});
  EXPECT_EQ(cancel.code, 75);
  const CliResult listed = cli({"status", "--json"});  // readers are not blocked (WAL)
  EXPECT_EQ(listed.code, 0) << listed.err;
  EXPECT_EQ(nlohmann::json::parse(listed.out).size(), 2u);

  ASSERT_EQ(write(release[1], &c, 1), 1);
  EXPECT_EQ(wait_exit(holder, 10), 0);
  std::erase(children_, holder);
  close(ready[0]);
  close(release[1]);

  const auto jobs = store().list();
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].name, "a");
  EXPECT_EQ(jobs[1].name, "b");
  EXPECT_EQ(jobs[0].status, JobStatus::Queued);
  EXPECT_EQ(submit(write_job("c", 1)), 3);
}

// --- 5: cancel ---------------------------------------------------------------------------

TEST_F(ServiceTest, CancelledQueuedJobNeverRuns) {
  const std::int64_t id = submit(write_job("queued", 1));
  const CliResult r = cli({"cancel", std::to_string(id)});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "quadtune cancel: job 1 cancelled (it was queued)\n");

  const CliResult w = cli({"worker", "--threads", "1"});
  EXPECT_EQ(w.code, 0) << w.err;
  EXPECT_THAT(w.err, ::testing::Not(HasSubstr("claimed")));
  const JobRecord j = job(id);
  EXPECT_EQ(j.status, JobStatus::Cancelled);
  EXPECT_EQ(j.attempts, 0);
  EXPECT_EQ(j.result_dir, "");

  const CliResult again = cli({"cancel", std::to_string(id)});
  EXPECT_EQ(again.code, 1);
  EXPECT_EQ(again.err, "quadtune cancel: job 1 has already finished (cancelled); nothing to cancel\n");
  const CliResult none = cli({"cancel", "9"});
  EXPECT_EQ(none.code, 1);
  EXPECT_EQ(none.err, "quadtune: error: " + quadtune::job_store_path(state_).string() +
                          ": no job 9\n");
}

TEST_F(ServiceTest, CancelledRunningJobStopsAfterItsBatchWithACheckpoint) {
  // Far more generations than run before the cancel lands (lanes make a batch fast).
  const std::int64_t id = submit(write_job("running", 200));
  const Child w = start_worker("cancel");
  ASSERT_TRUE(wait_for_progress(id)) << read_file(w.err);
  const CliResult r = cli({"cancel", std::to_string(id)});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("it will stop after its current batch"));
  EXPECT_EQ(finish_worker(w, 30), 0) << read_file(w.err);

  const JobRecord j = job(id);
  EXPECT_EQ(j.status, JobStatus::Cancelled);
  EXPECT_THAT(j.error, HasSubstr("cancelled while running, after "));
  const fs::path out = j.result_dir;
  EXPECT_TRUE(fs::exists(out / "checkpoint.json"));
  EXPECT_FALSE(fs::exists(out / "best.json"));
  EXPECT_LT(read_json(out / "summary.json").at("evaluations").get<long>(), 5 + 10 * 200);

  const CliResult detail = cli({"status", std::to_string(id)});
  EXPECT_EQ(detail.code, 0);
  EXPECT_THAT(detail.out, HasSubstr("status       cancelled"));
  EXPECT_THAT(detail.out, HasSubstr("result dir   " + out.string()));
  const CliResult exported = cli({"results", std::to_string(id), "--export", "json"});
  EXPECT_EQ(exported.code, 1);
  EXPECT_THAT(exported.err, HasSubstr("job 1 'running' is cancelled: no tuned gains to export"));
}

}  // namespace
