// CMA-ES through `quadtune tune` (determinism across threads, SIGKILL + --resume, bad
// options), `quadtune evaluate` and `tune --dry-run`.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "job_builder.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::read_file;
using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

// 15 PC gains: lambda = 12, so 20 generations.
std::string cmaes_job() {
  return testing::JobBuilder()
      .name("cmaes-killable")
      .checkpoint_seconds(0)  // the test waits for four checkpointed batches
      .seed(3)
      .task("p2p")
      .traj("T")
      .profile("paper")
      .algorithm("cmaes")
      .max_evaluations(240)
      .toml();
}

nlohmann::json read_json(const std::filesystem::path& p) { return nlohmann::json::parse(read_file(p)); }

std::string history_without_time(const std::filesystem::path& dir) {
  std::istringstream in(read_file(dir / "history.csv"));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

long checkpoint_batches(const std::filesystem::path& out) {
  try {
    return read_json(out / "checkpoint.json").at("batches").get<long>();
  } catch (...) {
    return 0;
  }
}

class CmaesJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("cmaes");
    write_file(*dir_ / "job.toml", cmaes_job());
    const testing::RunInputs inputs{{}, cmaes_job()};
    const auto shared = testing::shared_run("cmaes-reference", inputs, [](const std::filesystem::path& d) {
      write_file(d / "job.toml", cmaes_job());
      const auto r = run_quadtune("tune " + (d / "job.toml").string() + " --out " + (d / "ref").string() +
                                  " --threads 2 --quiet");
      ASSERT_EQ(r.exit_code, 0) << r.err;
    });
    std::filesystem::copy(shared / "ref", *dir_ / "ref", std::filesystem::copy_options::recursive);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
};
TempDir* CmaesJob::dir_ = nullptr;

TEST_F(CmaesJob, ImprovesOnTheBaseGainsInWholeGenerations) {
  const auto best = read_json(*dir_ / "ref" / "best.json");
  EXPECT_EQ(best["algorithm"], "cmaes");
  EXPECT_EQ(best["evaluations"], 240);
  EXPECT_EQ(best["generations"], 20);
  EXPECT_LT(best["cost"].get<double>(), best["base_cost"].get<double>());
}

TEST_F(CmaesJob, ARunKilledBySigkillResumesAtOneThreadToTheUninterruptedResult) {
  const auto out = *dir_ / "killed";
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    const std::string job = (*dir_ / "job.toml").string();
    execl(QUADTUNE_BINARY, QUADTUNE_BINARY, "tune", job.c_str(), "--out", out.c_str(), "--threads", "2", "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (checkpoint_batches(out) < 4 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_FALSE(std::filesystem::exists(out / "best.json")) << "the run finished before the signal reached it";
  const auto r = run_quadtune("tune " + (*dir_ / "job.toml").string() + " --out " + out.string() +
                              " --resume --threads 1 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = read_json(out / "best.json"), b = read_json(*dir_ / "ref" / "best.json");
  EXPECT_EQ(a["gains"], b["gains"]);
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(history_without_time(out), history_without_time(*dir_ / "ref"));
  EXPECT_GT(read_json(out / "summary.json")["replayed_batches"].get<long>(), 0);
}

TEST_F(CmaesJob, EvaluateGivesTheTunedCostForTheTunedGainsAtAnyThreadCount) {
  const auto best = read_json(*dir_ / "ref" / "best.json");
  nlohmann::json gains = nlohmann::json::object();
  nlohmann::json array = nlohmann::json::array();
  for (const auto& n : best["free"]) {
    gains[n.get<std::string>()] = best["gains"][n.get<std::string>()];
    array.push_back(best["gains"][n.get<std::string>()]);
  }
  const auto in = *dir_ / "vectors.jsonl";
  write_file(in, nlohmann::json({{"gains", gains}, {"id", 7}}).dump() + "\n\n" + array.dump() + "\n");
  const std::string job = (*dir_ / "job.toml").string();
  const auto one = run_quadtune("evaluate --job " + job + " --input " + in.string() + " --threads 1");
  const auto two = run_quadtune("evaluate --job " + job + " --input " + in.string() + " --threads 2 --chunk 1");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(one.out, two.out);
  std::istringstream lines(one.out);
  std::string l1, l2, l3;
  std::getline(lines, l1);
  std::getline(lines, l2);
  EXPECT_FALSE(std::getline(lines, l3));
  const auto a = nlohmann::json::parse(l1), b = nlohmann::json::parse(l2);
  EXPECT_EQ(a["line"], 1);
  EXPECT_EQ(a["id"], 7);
  EXPECT_EQ(b["line"], 3);
  EXPECT_FALSE(b.contains("id"));
  EXPECT_EQ(a["cost"], b["cost"]);
  // The gains go through the unit cube and back, as in the run: equal to the last bits.
  EXPECT_NEAR(a["cost"].get<double>(), best["cost"].get<double>(), 1e-9 * best["cost"].get<double>());
  ASSERT_EQ(a["cases"].size(), 1u);
  EXPECT_EQ(a["cases"][0]["label"], "nominal");
  EXPECT_EQ(a["cases"][0]["cost"], a["cost"]);
  EXPECT_EQ(a["cases"][0]["diverged"], false);
}

TEST_F(CmaesJob, EvaluateRefusesABadLineWithItsNumberAndWritesNothing) {
  const std::string job = (*dir_ / "job.toml").string();
  struct Case { std::string text, needle; };
  const Case cases[] = {
      {"[1, 2]\n", "bad.jsonl:1: an array of 2 values; the job has 15 free gains: kp_x, kp_y"},
      {"\n{\"gains\": {\"kp_x\": 1}}\n", "bad.jsonl:2: gain kp_y missing"},
      {"{\"gains\": {\"kq\": 1}}\n", "bad.jsonl:1: gain \"kq\" is not a free gain of this job"},
      {"\nnot json\n", "bad.jsonl:2: not JSON"},
      {"[100,1,1,1,1,1,1,1,1,1,1,1,1,1,1]\n", "bad.jsonl:1: gain kp_x = 100: outside the job's bounds [0.93026, 93.026]"},
      {"{\"gains\": {}, \"colour\": 1}\n", "bad.jsonl:1: unknown key \"colour\""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.needle);
    write_file(*dir_ / "bad.jsonl", c.text);
    const auto r = run_quadtune("evaluate --job " + job + " --input " + (*dir_ / "bad.jsonl").string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST_F(CmaesJob, DryRunPrintsThePlanAndWritesNothing) {
  const auto out = *dir_ / "dry";
  const auto r = run_quadtune("tune " + (*dir_ / "job.toml").string() + " --out " + out.string() + " --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("algorithm    cmaes, seed 3, 15 free gains, batches of 12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("evaluations  240 planned (240 simulations)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("estimate     "), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A population's batches run in SIMD lanes, so the estimate times a lane batch too (else it
// was several times the run's real length); one run at a time, or --simd off, uses the scalar
// time alone.
TEST_F(CmaesJob, DryRunTimesALaneBatchForAPopulationAndNotWithSimdOff) {
  const std::string job = (*dir_ / "job.toml").string();
  const auto lanes = run_quadtune("tune " + job + " --dry-run");
  ASSERT_EQ(lanes.exit_code, 0) << lanes.err;
  EXPECT_NE(lanes.out.find(" ms per batch of 8 in SIMD lanes)"), std::string::npos) << lanes.out;
  const auto off = run_quadtune("tune " + job + " --dry-run --simd off");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_EQ(off.out.find("SIMD lanes"), std::string::npos) << off.out;
  EXPECT_NE(off.out.find("estimate     "), std::string::npos) << off.out;
}

TEST(CmaesJobFile, BadOptionsNameKeyValueAndExpectationExit2AndWriteNothing) {
  TempDir d("cmaes-bad");
  const std::string head = "[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"cmaes\"\n";
  struct Case { std::string name, text, needle; };
  const Case cases[] = {
      {"lambda", head + "lambda = 3\n[budget]\nmax_evaluations = 100\n",
       "lambda.toml:5:10: optimizer.lambda = 3: below the smallest population, 4 (or 0 for the default"},
      {"sigma", head + "sigma0 = 2.0\n[budget]\nmax_evaluations = 100\n",
       "sigma.toml:5:10: optimizer.sigma0 = 2: must be in (0, 1]"},
      {"restarts", head + "restarts = \"often\"\n[budget]\nmax_evaluations = 100\n",
       "optimizer.restarts: \"often\" is not valid; expected \"none\", \"ipop\" or \"bipop\""},
      {"budget", head + "[budget]\nmax_evaluations = 11\n",
       "budget.toml:6:19: budget.max_evaluations = 11: below one CMA-ES generation of lambda = 12 points"},
      {"budget_lambda", head + "lambda = 40\n[budget]\nmax_evaluations = 30\n",
       "budget.max_evaluations = 30: below one CMA-ES generation of lambda = 40 points"},
      {"foreign", head + "nests = 10\n[budget]\nmax_evaluations = 100\n",
       "optimizer.nests: belongs to csa (cuckoo search), not cmaes"},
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
}

}  // namespace
}  // namespace quadtune
