// quadtune on MPI (docs/distributed.md): tune --mpi and validate --mpi give the plain run's
// outputs bit for bit at 1, 2 and 3 ranks; a worker under MPI drains two jobs, each once, with
// the plain worker's results, and a job whose MPI worker lost a rank is resumed by the next
// worker to the same result; the quick study on 2 ranks writes the plain study's tables;
// bench-optimizers' runs spread over 3 ranks are the plain runs; a rank killed mid-run, then
// --resume on 2 ranks, ends with the plain run's result; a hung rank is caught by the chunk
// timeout; bad input exits 2 before any rank evaluates. In a build without MPI, --mpi says so
// (exit 2).
//
// The ranks run under `mpirun --oversubscribe` (3 ranks on CI's 2 cores). CI runs as root, so
// each command sets the two variables Open MPI wants for that in its own environment.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>
#include <vector>

#include "job_builder.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

testing::CommandResult run_shell(const std::string& command) {
  TempDir tmp("mpicmd");
  const std::string cmd = command + " >'" + (tmp / "out").string() + "' 2>'" + (tmp / "err").string() +
                          "' </dev/null";
  const int status = std::system(cmd.c_str());
  testing::CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(tmp / "out");
  r.err = read_file(tmp / "err");
  return r;
}

TEST(Mpi, OutsideAnMpiLauncherOrWithoutMpiTheFlagExits2AndWritesNothing) {
  TempDir d("mpi-refused");
  // Whatever started the test, the child carries no launcher's mark.
  const auto r = run_shell(std::string("env -u OMPI_COMM_WORLD_SIZE -u PMIX_RANK -u PMI_RANK -u PMI_SIZE '") +
                           QUADTUNE_BINARY + "' tune " + source_path("data/jobs/quick-pc-p2p.toml") +
                           " --out " + (d / "out").string() + " --mpi --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
#if QUADTUNE_MPI
  EXPECT_NE(r.err.find("tune --mpi: not started by an MPI launcher"), std::string::npos) << r.err;
#else
  EXPECT_NE(r.err.find("tune --mpi: this quadtune was built without MPI"), std::string::npos) << r.err;
#endif
  EXPECT_FALSE(fs::exists(d / "out"));
}

#if QUADTUNE_MPI

// Two scenarios (20 pairs per batch of 10 nests: several chunks), a base-gain file beside the
// job in `dir` (which only rank 0 reads), and a validation of 20 runs with its envelope.
std::string small_job(const fs::path& dir) {
  JobTomlOptions beside;
  beside.base_dir = dir;
  return testing::JobBuilder()
      .name("mpi-small")
      .seed(3)
      .base_gains_file(dir / "pc.json")
      .task("p2p")
      .traj("T")
      .profile("paper")
      .scenario("nominal")
      .scenario("perturbed", [](Scenario& s) { s.seed = 4; })
      .algorithm("csa")
      .nests(10)
      .max_generations(3)
      .validation_runs(20)
      .toml(beside);
}

// Long enough (10 generations) for a kill to land mid-run; it checkpoints every batch, so
// that the tests can wait for a number of them.
std::string long_job() {
  return testing::JobBuilder()
      .name("mpi-long")
      .checkpoint_seconds(0)
      .seed(5)
      .task("p2p")
      .traj("T")
      .profile("paper")
      .scenario("nominal")
      .scenario("perturbed", [](Scenario& s) { s.seed = 2; })
      .algorithm("csa")
      .nests(10)
      .max_generations(12)
      .validation_runs(8)
      .toml();
}

/// `mpirun -np N quadtune ARGS` as a shell command; `tag` marks the ranks' environment. Not
/// bound to a core each (Open MPI's default at two ranks), so that --threads 2 gets two.
std::string mpirun(int n, const std::string& args, const std::string& tag = "none") {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 QUADTUNE_TEST_TAG=" + tag +
         " mpirun --oversubscribe --bind-to none -np " + std::to_string(n) + " -x QUADTUNE_TEST_TAG '" +
         QUADTUNE_BINARY + "' " + args;
}

/// `command` in the background, its stderr to `err`.
pid_t spawn_shell(const std::string& command, const fs::path& err = "/dev/null") {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", (command + " >/dev/null 2>'" + err.string() + "' </dev/null").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// The process whose command name starts with `comm` and whose environment holds every entry
/// of `env` (NAME=value); 0 if none.
pid_t find_process(const std::string& comm, const std::vector<std::string>& env) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!read_file(e.path() / "comm").starts_with(comm)) continue;
    std::vector<std::string> entries;
    std::istringstream in(read_file(e.path() / "environ"));
    for (std::string v; std::getline(in, v, '\0');) entries.push_back(v);
    const auto has = [&](const std::string& want) {
      return std::find(entries.begin(), entries.end(), want) != entries.end();
    };
    if (std::all_of(env.begin(), env.end(), has)) return std::stoi(name);
  }
  return 0;
}

/// The quadtune process of rank `rank` among those whose environment carries `tag`; 0 if none.
pid_t rank_process(const std::string& tag, int rank) {
  return find_process("quadtune", {"QUADTUNE_TEST_TAG=" + tag, "OMPI_COMM_WORLD_RANK=" + std::to_string(rank)});
}

/// The mpirun whose environment carries `tag`; 0 if none.
pid_t mpirun_process(const std::string& tag) { return find_process("mpirun\n", {"QUADTUNE_TEST_TAG=" + tag}); }

long checkpoint_batches(const fs::path& out) {
  try {
    return read_json(out / "checkpoint.json").at("batches").get<long>();
  } catch (...) {
    return 0;
  }
}

/// Until the run in `out` has checkpointed `n` batches (or 5 minutes have passed).
void wait_for_batches(const fs::path& out, long n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (checkpoint_batches(out) < n && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

/// history.csv without its elapsed-time column, the one field that may differ.
std::string history_without_time(const fs::path& dir) {
  std::istringstream in(read_file(dir / "history.csv"));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

void expect_same_run(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(read_file(a / "best.json"), read_file(b / "best.json")) << a << " vs " << b;
  EXPECT_EQ(history_without_time(a), history_without_time(b)) << a << " vs " << b;
  EXPECT_EQ(read_file(a / "validation.json"), read_file(b / "validation.json")) << a << " vs " << b;
}

/// `'quadtune' args`, run in `dir`: every path the outputs name is relative, so runs made in
/// different folders are comparable byte for byte.
std::string in_dir(const fs::path& dir, const std::string& command) {
  return "cd '" + dir.string() + "' && " + command;
}
std::string plain(const std::string& args) { return std::string("'") + QUADTUNE_BINARY + "' " + args; }

class MpiRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("mpi");
    auto inputs = [](const fs::path& d) {
      write_file(d / "pc.json", read_file(source_path("data/gains/untuned/pc.json")));
      write_file(d / "small.toml", small_job(d));
      write_file(d / "long.toml", long_job());
    };
    inputs(dir_->path());
    // The plain runs every MPI run must equal, made once per build and shared by the test
    // processes. Each is made as `out` (best.json and validation.json name it) and renamed.
    const testing::RunInputs in{{source_path("data/gains/untuned/pc.json")}, small_job(dir_->path()) + long_job()};
    const auto shared = testing::shared_run("mpi-plain", in, [&](const fs::path& d) {
      inputs(d);
      const auto r = run_shell(in_dir(d, plain("tune small.toml --out out --threads 2 --quiet")));
      ASSERT_EQ(r.exit_code, 0) << r.err;
      fs::rename(d / "out", d / "plain");
      const auto l = run_shell(in_dir(d, plain("tune long.toml --out out --threads 2 --quiet")));
      ASSERT_EQ(l.exit_code, 0) << l.err;
      fs::rename(d / "out", d / "long-plain");
    });
    for (const char* run : {"plain", "long-plain"})
      fs::copy(shared / run, *dir_ / run, fs::copy_options::recursive);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  /// The command run in the test's folder.
  static testing::CommandResult run(const std::string& command) { return run_shell(in_dir(dir_->path(), command)); }
  static fs::path out() { return *dir_ / "out"; }
  static TempDir* dir_;
};
TempDir* MpiRun::dir_ = nullptr;

TEST_F(MpiRun, TuneGivesThePlainRunsOutputsAtOneTwoAndThreeRanks) {
  struct Case {
    int ranks;
    std::string flags;
  };
  // The chunking and the threads per rank change nothing either.
  for (const Case& c : {Case{1, "--threads 1"}, Case{2, "--threads 1"}, Case{3, "--threads 1"},
                        Case{2, "--threads 2 --mpi-chunk 3"}}) {
    SCOPED_TRACE(std::to_string(c.ranks) + " ranks, " + c.flags);
    fs::remove_all(out());
    const auto r = run(mpirun(c.ranks, "tune small.toml --out out --mpi --quiet " + c.flags));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_same_run(out(), *dir_ / "plain");
  }
}

TEST_F(MpiRun, ValidateGivesThePlainValidationAtThreeRanks) {
  const auto plain_run = run(plain("validate plain/best.json --job small.toml --runs 30 --out v-plain --quiet"));
  ASSERT_LE(plain_run.exit_code, 1) << plain_run.err;
  const auto mpi = run(mpirun(3, "validate plain/best.json --job small.toml --runs 30 --out v-mpi --quiet --threads 1 --mpi"));
  EXPECT_EQ(mpi.exit_code, plain_run.exit_code) << mpi.err;
  std::string out = mpi.out;  // the same but for the folder it names
  for (std::size_t at; (at = out.find("v-mpi")) != std::string::npos;) out.replace(at, 5, "v-plain");
  EXPECT_EQ(out, plain_run.out);
  EXPECT_EQ(read_file(*dir_ / "v-mpi" / "validation.json"), read_file(*dir_ / "v-plain" / "validation.json"));
  EXPECT_EQ(read_file(*dir_ / "v-mpi" / "validation.html"), read_file(*dir_ / "v-plain" / "validation.html"));
}

TEST_F(MpiRun, AKilledRankEndsTheJobAndResumeOnTwoRanksGivesThePlainResult) {
  fs::remove_all(out());
  const std::string tag = "kill-" + std::to_string(getpid());
  const pid_t job = spawn_shell(in_dir(dir_->path(), mpirun(3, "tune long.toml --out out --mpi --quiet --threads 1", tag)));
  wait_for_batches(out(), 3);
  const pid_t rank1 = rank_process(tag, 1);
  ASSERT_GT(rank1, 0) << "rank 1 not found";
  kill(rank1, SIGKILL);
  int status = 0;
  waitpid(job, &status, 0);
  ASSERT_FALSE(fs::exists(out() / "best.json")) << "the run finished before the kill; make long_job() longer";
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0);  // Open MPI tore the job down
  const long batches = checkpoint_batches(out());
  EXPECT_GE(batches, 3);
  const auto r = run(mpirun(2, "tune long.toml --out out --mpi --resume --quiet --threads 1"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_run(out(), *dir_ / "long-plain");
  EXPECT_GE(read_json(out() / "summary.json")["replayed_batches"].get<long>(), batches);
}

// mpirun passes a SIGTERM on to every rank: the other ranks must see the batch in flight
// through with rank 0, which then checkpoints and says so, as a plain tune does.
TEST_F(MpiRun, SigtermToMpirunStopsTuneAfterACheckpointAndThePlainResumeGivesThePlainResult) {
  fs::remove_all(out());
  const std::string tag = "term-" + std::to_string(getpid());
  TempDir logs("mpi-term");
  const std::string command =
      in_dir(dir_->path(), mpirun(2, "tune long.toml --out out --mpi --quiet --threads 1", tag));
  const pid_t pid = spawn_shell(command, logs / "err");
  wait_for_batches(out(), 2);
  const pid_t launcher = mpirun_process(tag);
  ASSERT_GT(launcher, 0) << "mpirun not found";
  kill(launcher, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_FALSE(fs::exists(out() / "best.json")) << "the run finished before the signal; make long_job() longer";
  const std::string err = read_file(logs / "err");
  EXPECT_NE(err.find("quadtune tune: interrupted after "), std::string::npos) << err;
  EXPECT_NE(err.find("checkpoint written in out"), std::string::npos) << err;
  EXPECT_GE(checkpoint_batches(out()), 2);
  const auto r = run(plain("tune long.toml --out out --resume --quiet --threads 2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_run(out(), *dir_ / "long-plain");
}

TEST_F(MpiRun, AHungRankIsCaughtByTheChunkTimeoutAndThePlainResumeGivesThePlainResult) {
  fs::remove_all(out());
  const std::string tag = "hang-" + std::to_string(getpid());
  TempDir logs("mpi-hang");
  const std::string command =
      in_dir(dir_->path(), mpirun(2, "tune long.toml --out out --mpi --quiet --threads 1 --mpi-timeout 2", tag));
  const pid_t pid = spawn_shell(command, logs / "err");
  wait_for_batches(out(), 2);
  const pid_t rank1 = rank_process(tag, 1);
  ASSERT_GT(rank1, 0) << "rank 1 not found";
  kill(rank1, SIGSTOP);  // alive, and silent: a hang
  int status = 0;
  waitpid(pid, &status, 0);
  kill(rank1, SIGKILL);  // should Open MPI have left it stopped
  ASSERT_FALSE(fs::exists(out() / "best.json")) << "the run finished before the hang; make long_job() longer";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0);
  const std::string err = read_file(logs / "err");
  EXPECT_NE(err.find("quadtune: error: MPI rank 1 (host "), std::string::npos) << err;
  EXPECT_NE(err.find("within 2 s (--mpi-timeout)"), std::string::npos) << err;
  const auto r = run(plain("tune long.toml --out out --resume --quiet --threads 2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_run(out(), *dir_ / "long-plain");
}

TEST_F(MpiRun, AnInvalidJobGivesRankZerosMessageOnceExit2AndNothingWritten) {
  write_file(*dir_ / "bad.toml", small_job(dir_->path()) + "\n[cost]\ncolour = 3\n");
  fs::remove_all(out());
  const auto r = run(mpirun(3, "tune bad.toml --out out --mpi --quiet"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const auto p = run(plain("tune bad.toml --out out --quiet"));
  ASSERT_EQ(p.exit_code, 2);
  const std::string message = p.err.substr(0, p.err.find('\n'));
  ASSERT_NE(message.find("bad.toml:"), std::string::npos) << p.err;
  const std::size_t first = r.err.find(message);
  ASSERT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(message, first + 1), std::string::npos) << "printed by more than rank 0:\n" << r.err;
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(MpiRun, AnExistingRunIsRefusedOnRankZeroBeforeAnyRankEvaluates) {
  const auto r = run(mpirun(2, "tune small.toml --out plain --mpi --quiet"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("already exists; continue it with --resume or choose another with --out"), std::string::npos)
      << r.err;
}

TEST_F(MpiRun, AWorkerUnderMpiDrainsTwoJobsExactlyOnceWithThePlainWorkersResults) {
  // Two jobs with different cases, so that ranks that kept the first job would give the second
  // wrong costs; the first refers to a gain file only rank 0 reads.
  std::string second = small_job(dir_->path());
  second.replace(second.find("mpi-small"), 9, "mpi-other");
  second.replace(second.find("seed = 3"), 8, "seed = 8");
  second.replace(second.find("seed = 4"), 8, "seed = 6");  // another perturbed plant: other cases
  write_file(*dir_ / "other.toml", second);
  // The same state folder (its paths end up in the outputs) for the plain worker, then the
  // MPI worker on 3 ranks; each is renamed when it has drained the queue.
  std::string mpi_log;
  for (const std::string mode : {"plain", "mpi"}) {
    SCOPED_TRACE(mode);
    fs::remove_all(*dir_ / "s");
    for (const char* job : {"small.toml", "other.toml"}) {
      const auto sub = run(plain(std::string("submit ") + job + " --state s"));
      ASSERT_EQ(sub.exit_code, 0) << sub.err;
    }
    const auto w = run(mode == "plain" ? plain("worker --state s --threads 2")
                                       : mpirun(3, "worker --state s --mpi --threads 1"));
    ASSERT_EQ(w.exit_code, 0) << w.err;
    if (mode == "mpi") mpi_log = w.err;
    const auto st = run(plain("status --state s --json"));
    ASSERT_EQ(st.exit_code, 0) << st.err;
    const nlohmann::json jobs = nlohmann::json::parse(st.out);
    const nlohmann::json& list = jobs.is_array() ? jobs : jobs.at("jobs");
    ASSERT_EQ(list.size(), 2u) << st.out;
    for (const auto& j : list) {
      EXPECT_EQ(j.at("status"), "done") << j.dump();
      EXPECT_EQ(j.at("attempts"), 1) << j.dump();
    }
    fs::rename(*dir_ / "s", *dir_ / ("s-" + mode));
  }
  for (const char* id : {"1", "2"}) {
    const std::string needle = std::string("claimed job ") + id + " ";
    const std::size_t first = mpi_log.find(needle);
    EXPECT_NE(first, std::string::npos) << mpi_log;
    EXPECT_EQ(mpi_log.find(needle, first + 1), std::string::npos) << "claimed twice:\n" << mpi_log;
  }
  for (const char* run_dir : {"runs/1-mpi-small", "runs/2-mpi-other"})
    expect_same_run(*dir_ / "s-mpi" / run_dir, *dir_ / "s-plain" / run_dir);
  // The two jobs are different runs: the second is not the first one again.
  EXPECT_NE(read_file(*dir_ / "s-mpi/runs/1-mpi-small/best.json"), read_file(*dir_ / "s-mpi/runs/2-mpi-other/best.json"));
}

TEST(MpiReproduce, TheQuickStudyOnTwoRanksWritesThePlainStudysTables) {
  // Tunings (TG, TG-R) and held-out validations all go through the ranks, job after job.
  const fs::path plain_study = testing::quick_study() / "full";
  TempDir d("mpi-repro");
  const auto r = run_shell(mpirun(2, "reproduce --quick --quiet --threads 1 --mpi --out '" + (d / "study").string() + "'"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int tables = 0;
  for (const auto& e : fs::directory_iterator(plain_study / "tables")) {
    if (e.path().extension() != ".csv") continue;
    ++tables;
    EXPECT_EQ(read_file(d / "study" / "tables" / e.path().filename()), read_file(e.path())) << e.path().filename();
  }
  EXPECT_GT(tables, 5);
  EXPECT_TRUE(fs::exists(d / "study" / "tables" / "fragility.csv"));
}

/// best.json without the fields that name where its run and job were.
nlohmann::json without_paths(nlohmann::json j) {
  for (const char* k : {"job_file", "source"}) j.erase(k);
  return j;
}

TEST_F(MpiRun, AJobWhoseMpiWorkerLostARankGoesBackToTheQueueAndThePlainWorkerResumesIt) {
  const fs::path state = *dir_ / "s-killed";
  fs::remove_all(state);
  const auto sub = run(plain("submit long.toml --state s-killed"));
  ASSERT_EQ(sub.exit_code, 0) << sub.err;
  const std::string tag = "worker-kill-" + std::to_string(getpid());
  const pid_t w = spawn_shell(in_dir(dir_->path(), mpirun(3, "worker --state s-killed --mpi --threads 1 --lease 2", tag)));
  const fs::path run_dir = state / "runs" / "1-mpi-long";
  wait_for_batches(run_dir, 3);
  const pid_t rank1 = rank_process(tag, 1);
  ASSERT_GT(rank1, 0) << "rank 1 not found";
  kill(rank1, SIGKILL);
  int status = 0;
  waitpid(w, &status, 0);
  ASSERT_FALSE(fs::exists(run_dir / "best.json")) << "the job finished before the kill; make long_job() longer";
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0);  // Open MPI tore the worker down
  // The job still holds the dead worker's lease; once it runs out, the next worker takes the
  // job and resumes it from the checkpoint.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  const auto next = run(plain("worker --state s-killed --threads 2"));
  ASSERT_EQ(next.exit_code, 0) << next.err;
  EXPECT_NE(next.err.find("resuming from the checkpoint"), std::string::npos) << next.err;
  const auto st = run(plain("status --state s-killed --json"));
  const nlohmann::json jobs = nlohmann::json::parse(st.out);
  const nlohmann::json& list = jobs.is_array() ? jobs : jobs.at("jobs");
  ASSERT_EQ(list.size(), 1u) << st.out;
  EXPECT_EQ(list[0].at("status"), "done") << st.out;
  EXPECT_EQ(list[0].at("attempts"), 2) << st.out;
  // The uninterrupted run's result (its paths aside: it was `tune --out out`).
  EXPECT_TRUE(without_paths(read_json(run_dir / "best.json")) == without_paths(read_json(*dir_ / "long-plain" / "best.json")))
      << read_file(run_dir / "best.json");
  EXPECT_EQ(history_without_time(run_dir), history_without_time(*dir_ / "long-plain"));
  // The held-out runs (the summary's reproduce lines name the run's own paths).
  EXPECT_TRUE(read_json(run_dir / "validation.json").at("run_list") ==
              read_json(*dir_ / "long-plain" / "validation.json").at("run_list"));
}

/// suite.csv without its wall-time column, the one field that may differ.
std::string csv_without_wall_time(const fs::path& file) {
  std::istringstream in(read_file(file));
  std::string line, out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (cells.size() > 7) cells.erase(cells.begin() + 7);  // problem,budget,algorithm,seed,best,gap,evaluations,wall_s,...
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

TEST(MpiBenchOptimizers, RunsSpreadOverThreeRanksAreThePlainRunsAndAPlainRunReadsThemBack) {
  TempDir d("mpi-bench");
  const std::string args =
      "bench-optimizers --problems pc-p2p --budgets 40 --seeds 2 --algorithms csa,LN_SBPLX,cmaes --threads 1 --out ";
  const auto p = run_shell(in_dir(d.path(), plain(args + "plain")));
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto m = run_shell(in_dir(d.path(), mpirun(3, args + "spread --mpi")));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  ASSERT_TRUE(fs::exists(d / "spread" / "suite.csv")) << m.err;
  const std::string header = "problem,budget,algorithm,seed,best,gap,evaluations,wall_s";
  ASSERT_EQ(read_file(d / "plain" / "suite.csv").rfind(header, 0), 0u) << "the column this test drops moved";
  EXPECT_EQ(csv_without_wall_time(d / "spread" / "suite.csv"), csv_without_wall_time(d / "plain" / "suite.csv"));
  // The runs the ranks made are the cache a plain run resumes from: it runs none again.
  const auto again = run_shell(in_dir(d.path(), plain(args + "spread")));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.err.find(" s\n"), std::string::npos) << "a run was made again:\n" << again.err;
  EXPECT_NE(again.err.find("(read back)"), std::string::npos) << again.err;
}

#endif  // QUADTUNE_MPI

}  // namespace
}  // namespace quadtune
