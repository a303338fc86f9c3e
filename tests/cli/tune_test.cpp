// quadtune tune: tuning jobs end to end, determinism across thread counts, overnight safety
// (SIGINT and SIGKILL, then --resume) and the job-file errors.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "core/gain_set.hpp"
#include "job_builder.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::read_file;
using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

// A job slower than the quick one (210 evaluations), so that a signal can land mid-run; it
// checkpoints every batch, so that the tests can wait for a number of them.
const std::string& killable_job() {
  static const std::string text = testing::JobBuilder()
                                      .name("killable")
                                      .checkpoint_seconds(0)
                                      .seed(7)
                                      .controller("pc")
                                      .task("p2p")
                                      .traj("T")
                                      .profile("paper")
                                      .algorithm("csa")
                                      .nests(10)
                                      .max_generations(10)
                                      .toml();
  return text;
}

nlohmann::json read_json(const std::filesystem::path& p) { return nlohmann::json::parse(read_file(p)); }

/// history.csv without its elapsed-time column, the one field that may differ.
std::string history_without_time(const std::filesystem::path& dir) {
  std::istringstream in(read_file(dir / "history.csv"));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

pid_t spawn_tune(const std::string& job, const std::filesystem::path& out, int threads) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    const std::string t = std::to_string(threads);
    execl(QUADTUNE_BINARY, QUADTUNE_BINARY, "tune", job.c_str(), "--out", out.c_str(), "--threads",
          t.c_str(), "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

long checkpoint_batches(const std::filesystem::path& out) {
  try {
    return read_json(out / "checkpoint.json").at("batches").get<long>();
  } catch (...) {
    return 0;
  }
}

/// A run that wrote best.json finished before the signal reached it (a loaded machine, or a
/// faster build); the test then says so instead of failing on the exit status.
constexpr const char* kEndedBeforeTheSignal =
    "the run finished before the signal reached it; make killable_job() longer";

/// Starts a run, waits until `batches` batches are checkpointed, sends `sig`, returns the
/// exit status.
int interrupt_run(const std::string& job, const std::filesystem::path& out, int sig, long batches) {
  const pid_t pid = spawn_tune(job, out, 2);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (checkpoint_batches(out) < batches && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

class TuneJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("tune");
    write_file(*dir_ / "killable.toml", killable_job());
    // The two reference runs are made once per build and shared by the test processes.
    const testing::RunInputs inputs{{source_path("data/jobs/quick-pc-p2p.toml")}, killable_job()};
    const auto shared = testing::shared_run("tune-reference", inputs, [](const std::filesystem::path& d) {
      write_file(d / "killable.toml", killable_job());
      const auto r = run_quadtune("tune " + source_path("data/jobs/quick-pc-p2p.toml") + " --out " +
                                  (d / "quick2").string() + " --threads 2 --quiet");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const auto k = run_quadtune("tune " + (d / "killable.toml").string() + " --out " +
                                  (d / "killable-ref").string() + " --threads 2 --quiet");
      ASSERT_EQ(k.exit_code, 0) << k.err;
    });
    std::filesystem::copy(shared / "quick2", *dir_ / "quick2", std::filesystem::copy_options::recursive);
    std::filesystem::copy(shared / "killable-ref", *dir_ / "killable-ref", std::filesystem::copy_options::recursive);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
};
TempDir* TuneJob::dir_ = nullptr;

TEST_F(TuneJob, AQuickPcJobEndsBelowTheCostOfTheUntunedGains) {
  const auto best = read_json(*dir_ / "quick2" / "best.json");
  EXPECT_LT(best["cost"].get<double>(), best["base_cost"].get<double>());
  EXPECT_EQ(best["evaluations"], 110);
  EXPECT_EQ(best["stop_reason"], "max_generations");
  for (const char* f : {"history.csv", "summary.json", "tune.log", "job.toml", "checkpoint.json"})
    EXPECT_TRUE(std::filesystem::exists(*dir_ / "quick2" / f)) << f;
}

TEST_F(TuneJob, BestJsonIsAGainSetThatSimulateReproduces) {
  const auto best = read_json(*dir_ / "quick2" / "best.json");
  const GainSet g = read_gain_set(*dir_ / "quick2" / "best.json");
  EXPECT_EQ(g.controller, ControllerKind::PC);
  const auto r = run_quadtune("simulate --controller pc --task p2p --traj T --profile paper --json --gains " +
                              (*dir_ / "quick2" / "best.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(r.out)["L"].get<double>(), best["cost"].get<double>());
}

TEST_F(TuneJob, OneAndTwoThreadsGiveIdenticalGainsAndHistory) {
  const auto r = run_quadtune("tune " + source_path("data/jobs/quick-pc-p2p.toml") + " --out " +
                              (*dir_ / "quick1").string() + " --threads 1 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(*dir_ / "quick1" / "best.json")["gains"], read_json(*dir_ / "quick2" / "best.json")["gains"]);
  EXPECT_EQ(history_without_time(*dir_ / "quick1"), history_without_time(*dir_ / "quick2"));
}

TEST_F(TuneJob, TheLanesGiveTheScalarPathsGainsAndHistory) {
  // The lanes are the default (--simd auto, eight runs per batch on each thread); --simd off
  // runs one simulation at a time (docs/model.md#simulations-in-lanes).
  const auto r = run_quadtune("tune " + source_path("data/jobs/quick-pc-p2p.toml") + " --out " +
                              (*dir_ / "quick-scalar").string() + " --threads 1 --simd off --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(*dir_ / "quick-scalar" / "best.json")["gains"],
            read_json(*dir_ / "quick2" / "best.json")["gains"]);
  EXPECT_EQ(read_json(*dir_ / "quick-scalar" / "best.json")["cost"],
            read_json(*dir_ / "quick2" / "best.json")["cost"]);
  EXPECT_EQ(history_without_time(*dir_ / "quick-scalar"), history_without_time(*dir_ / "quick2"));
}

TEST_F(TuneJob, AnUnknownSimdTargetExitsWith2AndWritesNothing) {
  const auto r = run_quadtune("tune " + source_path("data/jobs/quick-pc-p2p.toml") + " --out " +
                              (*dir_ / "simd-bad").string() + " --simd avx1024 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--simd = avx1024: expected one of auto"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "simd-bad"));
}

TEST_F(TuneJob, ARunStoppedBySigintResumesToTheUninterruptedResult) {
  const auto out = *dir_ / "sigint";
  const int status = interrupt_run((*dir_ / "killable.toml").string(), out, SIGINT, 3);
  ASSERT_FALSE(std::filesystem::exists(out / "best.json")) << kEndedBeforeTheSignal;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(read_json(out / "checkpoint.json")["state"]["status"], "interrupted");
  const auto r = run_quadtune("tune " + (*dir_ / "killable.toml").string() + " --out " + out.string() +
                              " --resume --threads 1 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = read_json(out / "best.json"), b = read_json(*dir_ / "killable-ref" / "best.json");
  EXPECT_EQ(a["gains"], b["gains"]);
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(a["evaluations"], b["evaluations"]);
  EXPECT_EQ(history_without_time(out), history_without_time(*dir_ / "killable-ref"));
  EXPECT_GT(read_json(out / "summary.json")["replayed_batches"].get<long>(), 0);
}

TEST_F(TuneJob, ARunKilledBySigkillResumesToTheUninterruptedResult) {
  const auto out = *dir_ / "sigkill";
  const int status = interrupt_run((*dir_ / "killable.toml").string(), out, SIGKILL, 5);
  ASSERT_FALSE(std::filesystem::exists(out / "best.json")) << kEndedBeforeTheSignal;
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  const auto r = run_quadtune("tune " + (*dir_ / "killable.toml").string() + " --out " + out.string() +
                              " --resume --threads 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = read_json(out / "best.json"), b = read_json(*dir_ / "killable-ref" / "best.json");
  EXPECT_EQ(a["gains"], b["gains"]);
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(history_without_time(out), history_without_time(*dir_ / "killable-ref"));
}

TEST_F(TuneJob, ARunKilledBetweenTimedCheckpointsEvaluatesTheLostBatchesAgainToTheSameResult) {
  // The default schedule: a checkpoint after the first batch, the next one 2 s later. A kill
  // a few batches in finds history.csv (flushed every batch) ahead of the checkpoint.
  std::string text = killable_job();
  text.erase(text.find("checkpoint_seconds = 0\n"), std::string("checkpoint_seconds = 0\n").size());
  const auto job = *dir_ / "killable-timed.toml";
  write_file(job, text);
  const auto out = *dir_ / "sigkill-timed";
  const pid_t pid = spawn_tune(job.string(), out, 2);
  auto history_rows = [&] {
    if (!std::filesystem::exists(out / "history.csv")) return -1L;
    std::istringstream in(read_file(out / "history.csv"));
    long n = -1;  // the header
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while ((checkpoint_batches(out) < 1 || history_rows() < 4) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_FALSE(std::filesystem::exists(out / "best.json")) << kEndedBeforeTheSignal;
  const long checkpointed = checkpoint_batches(out);
  EXPECT_LT(checkpointed, history_rows());

  const auto r = run_quadtune("tune " + job.string() + " --out " + out.string() + " --resume --threads 1 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(out / "summary.json")["replayed_batches"].get<long>(), checkpointed);
  const auto a = read_json(out / "best.json"), b = read_json(*dir_ / "killable-ref" / "best.json");
  EXPECT_EQ(a["gains"], b["gains"]);
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(history_without_time(out), history_without_time(*dir_ / "killable-ref"));
}

TEST_F(TuneJob, AnExistingOutputDirectoryIsNeverOverwritten) {
  const auto before = read_file(*dir_ / "quick2" / "best.json");
  const auto r = run_quadtune("tune " + source_path("data/jobs/quick-pc-p2p.toml") + " --out " +
                              (*dir_ / "quick2").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already exists; continue it with --resume or choose another with --out"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(*dir_ / "quick2" / "best.json"), before);
  const auto again = run_quadtune("tune " + source_path("data/jobs/quick-pc-p2p.toml") + " --out " +
                                  (*dir_ / "quick2").string() + " --resume --quiet");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("already finished"), std::string::npos) << again.err;
}

TEST_F(TuneJob, ResumeRefusesAMissingCheckpointAndAChangedJob) {
  const auto none = run_quadtune("tune " + (*dir_ / "killable.toml").string() + " --out " +
                                 (*dir_ / "nothing-here").string() + " --resume --quiet");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no checkpoint to resume from"), std::string::npos) << none.err;

  const auto out = *dir_ / "changed";
  interrupt_run((*dir_ / "killable.toml").string(), out, SIGINT, 1);
  write_file(*dir_ / "changed.toml", killable_job() + "\n# edited\n");
  const auto r = run_quadtune("tune " + (*dir_ / "changed.toml").string() + " --out " + out.string() + " --resume --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the job file differs"), std::string::npos) << r.err;
}

TEST_F(TuneJob, ExportWritesEveryFormat) {
  // --force: tuned on the nominal plant alone, quick-pc-p2p's gains do worse than its base on
  // the perturbed held-out flights, which export refuses (validate_cli_test checks that); the
  // formats are what this test is about.
  const std::string best = (*dir_ / "quick2" / "best.json").string() + " --force";
  const auto json = run_quadtune("export " + best + " --format json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(nlohmann::json::parse(json.out)["gains"],
            read_json(*dir_ / "quick2" / "best.json")["gains"]);
  const auto csv = run_quadtune("export " + best + " --format csv");
  EXPECT_EQ(csv.out.rfind("controller,gain,value\npc,kp_x,", 0), 0u) << csv.out;
  const auto yaml = run_quadtune("export " + best + " --format yaml");
  EXPECT_NE(yaml.out.find("controller: pc\n"), std::string::npos);
  EXPECT_NE(yaml.out.find("\n  k_psi: "), std::string::npos);
  const auto cpp = run_quadtune("export " + best + " --format cpp");
  EXPECT_NE(cpp.out.find("struct PCGains {"), std::string::npos);
  EXPECT_NE(cpp.out.find("inline constexpr PCGains kPCTuned{};"), std::string::npos);
  const auto ros2 = run_quadtune("export " + best + " --format ros2");
  EXPECT_NE(ros2.out.find("\nquadtune_controller:\n  ros__parameters:\n"), std::string::npos) << ros2.out;
  EXPECT_NE(ros2.out.find("\n      k_psi: "), std::string::npos) << ros2.out;
  const auto matlab = run_quadtune("export " + best + " --format matlab");
  EXPECT_NE(matlab.out.find("\nk_psi = "), std::string::npos) << matlab.out;
  EXPECT_NE(matlab.out.find("\npc_gains.k_psi = k_psi;\n"), std::string::npos) << matlab.out;
  const auto bad = run_quadtune("export " + best + " --format xml");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--format = xml: expected json, csv, yaml, cpp, ros2, matlab, px4-params or px4-shell"),
            std::string::npos)
      << bad.err;
}

TEST(TuneJobFile, BadJobFilesNameFileKeyAndExpectationExit2AndWriteNothing) {
  TempDir d("badjobs");
  const std::string ok_tail = "\n[budget]\nmax_generations = 1\n";
  struct Case { std::string name, text, needle; };
  const Case cases[] = {
      {"syntax", "name = \"x\"\n[controller\nkind = \"pc\"\n", "syntax.toml:2:"},
      {"unknown_key", "[controller]\nkind = \"pc\"\nbase_gains = \"paper\"\ncolour = 3\n" + ok_tail,
       "unknown_key.toml:4:10: controller.colour: unknown key; expected one of kind, base_gains"},
      {"wrong_type", "[controller]\nkind = \"pc\"\nbounds_factor = \"ten\"\n" + ok_tail,
       "wrong_type.toml:3:17: controller.bounds_factor: expected a number, got a string"},
      {"bounds", "[controller]\nkind = \"pc\"\n[controller.bounds]\nkp_x = [5.0, 1.0]\n" + ok_tail,
       "bounds.toml:4:8: controller.bounds.kp_x: lower bound 5 is not below upper bound 1"},
      {"controller", "[controller]\nkind = \"xy\"\n" + ok_tail,
       "controller.toml:2:8: controller.kind: \"xy\" is not valid; expected \"pc\", \"wc\", \"mc\", \"sc\" or \"px4\""},
      {"algorithm", "[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"GN_MAGIC\"\n" + ok_tail,
       "algorithm.toml:4:13: optimizer.algorithm: \"GN_MAGIC\" is not offered; expected one of auto, csa, cmaes, nsga2, GN_DIRECT"},
      {"gains_file", "[controller]\nkind = \"pc\"\nbase_gains = \"nowhere.json\"\n" + ok_tail,
       "gains_file.toml:3:14: controller.base_gains: "},
      {"no_budget", "[controller]\nkind = \"pc\"\n", "no_budget.toml: budget: missing table [budget]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto file = d / (c.name + ".toml");
    write_file(file, c.text);
    const auto out = d / ("out-" + c.name);
    const auto r = run_quadtune("tune " + file.string() + " --out " + out.string() + " --quiet");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  const auto missing = run_quadtune("tune " + (d / "absent.toml").string() + " --quiet");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("absent.toml: cannot read the job file"), std::string::npos);
}

}  // namespace
}  // namespace quadtune

namespace quadtune {
namespace {

// A job the lanes refuse (the adaptive DP45 solver, a [simulation] key every scenario shares)
// runs one run at a time, 2-7x slower: the dry run, the progress and tune.log say so for each
// scenario, with the lanes' own reason.
TEST(TuneLanes, ADryRunTheProgressAndTheLogNameTheCasesOutsideTheLanes) {
  TempDir dir("tune-lanes");
  testing::JobBuilder()
      .name("adaptive")
      .algorithm("csa")
      .nests(5)
      .max_evaluations(15)
      .validation_runs(0)
      .shared([](Scenario& s) { s.method = IntegratorMethod::DP45; })
      .scenario("nominal").label("calm")
      .scenario("nominal", [](Scenario& s) { s.rotor_time_constant = 0.02; }).label("laggy")
      .write(dir / "job.toml");
  const std::string job = (dir / "job.toml").string();
  const std::string line = "scenario \"laggy\" (1 case) runs one run at a time, outside the SIMD lanes: ";
  const auto dry = run_quadtune("tune " + job + " --dry-run --out " + (dir / "dry").string());
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_NE(dry.out.find("  lanes        scenario \"calm\" (1 case) runs one run at a time"), std::string::npos) << dry.out;
  EXPECT_NE(dry.out.find(line), std::string::npos) << dry.out;

  const auto run = run_quadtune("tune " + job + " --out " + (dir / "run").string() + " --threads 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto note = run.err.find("tune adaptive: note: " + line);
  ASSERT_NE(note, std::string::npos) << run.err;
  EXPECT_LT(note, run.err.find(" gen ")) << "before the first progress line";
  EXPECT_NE(read_file(dir / "run" / "tune.log").find(line), std::string::npos);

  const auto off = run_quadtune("tune " + job + " --dry-run --simd off --out " + (dir / "dry").string());
  EXPECT_NE(off.out.find("  lanes        every case (2 cases) runs one at a time: the lanes are off (--simd off)"),
            std::string::npos) << off.out;
}

}  // namespace
}  // namespace quadtune
