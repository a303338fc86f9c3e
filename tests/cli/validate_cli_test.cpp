// quadtune validate and simulate --job --validation-run: exit codes, outputs, nothing written
// on bad input, and the listed command reproducing a run's L exactly; every tune ends with a
// validation of its best gains.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_support.hpp"
#include "xml_wellformed.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

// As in validation_test: scenario "heavy" (every third run) cannot fly, the others complete.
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

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

/// The listed command, run with this build's binary and --json.
nlohmann::json run_listed(const std::string& command) {
  const std::string prefix = "quadtune ";
  EXPECT_TRUE(command.starts_with(prefix)) << command;
  const auto r = run_quadtune(command.substr(prefix.size()) + " --json");
  EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.err;
  return nlohmann::json::parse(r.out);
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(ValidateCli, ExitsOneListsEveryFailureAndItsCommandReproducesTheRun) {
  TempDir d("validate");
  write_file(d / "job.toml", kKnownFailuresJob);
  const std::string gains = source_path("data/gains/untuned/pc.json");
  const auto r = run_quadtune("validate " + gains + " --job " + quote(d / "job.toml") +
                              " --runs 9 --seed 11 --threads 2 --out " + quote(d / "out"));
  ASSERT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("failures      3 of 9"), std::string::npos) << r.out;
  const nlohmann::json j = read_json(d / "out/validation.json");
  EXPECT_EQ(j["runs"], 9);
  EXPECT_EQ(j["failures"], 3);
  EXPECT_EQ(j["seed"], 11);
  ASSERT_EQ(j["failed_runs"].size(), 3u);
  for (const auto& f : j["failed_runs"]) {
    EXPECT_TRUE(f["failed"].get<bool>());
    EXPECT_NE(f["reproduce"].get<std::string>().find("--validation-seed 11"), std::string::npos);
  }
  // A failed run and the worst completed run, each rebuilt alone by its listed command.
  const nlohmann::json& failed = j["failed_runs"][0];
  const nlohmann::json again = run_listed(failed["reproduce"]);
  EXPECT_EQ(again["L"].get<double>(), failed["L"].get<double>());
  EXPECT_EQ(again["status"], failed["status"]);
  EXPECT_EQ(again["t_end"].get<double>(), failed["t_end"].get<double>());
  EXPECT_EQ(again["label"], failed["label"]);
  const nlohmann::json& completed = j["worst_runs"][3];
  ASSERT_FALSE(completed["failed"].get<bool>());
  const nlohmann::json same = run_listed(completed["reproduce"]);
  EXPECT_EQ(same["L"].get<double>(), completed["L"].get<double>());
  EXPECT_EQ(same["peak_current"].get<double>(), completed["peak_current"].get<double>());
  // validation.html: well-formed and self-contained.
  const std::string html = read_file(d / "out/validation.html");
  EXPECT_EQ(testing::xml_problem(html), "");
  std::string rest = html;
  for (const std::string ns : {"xmlns=\"http://www.w3.org/1999/xhtml\"",
                               "xmlns=\"http://www.w3.org/2000/svg\""})
    for (std::size_t p; (p = rest.find(ns)) != std::string::npos;) rest.erase(p, ns.size());
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_EQ(rest.find("https://"), std::string::npos);
}

TEST(ValidateCli, ExitsZeroWhenNoRunFails) {
  TempDir d("validate");
  const auto r = run_quadtune("validate " + source_path("data/gains/untuned/pc.json") + " --job " +
                              source_path("data/jobs/quick-pc-p2p.toml") +
                              " --runs 6 --threads 2 --quiet --json --out " + quote(d / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["failures"], 0);
  EXPECT_EQ(s["runs"], 6);
  EXPECT_TRUE(fs::exists(d / "out/validation.json"));
  EXPECT_TRUE(fs::exists(d / "out/validation.html"));
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
}

TEST(ValidateCli, WithAnUncertaintySetTheListedCommandRebuildsTheDrawnVehicle) {
  TempDir d("validate");
  const auto r = run_quadtune("validate " + source_path("data/gains/untuned/pc.json") + " --job " +
                              source_path("data/jobs/robust-uncertain-pc-p2p.toml") +
                              " --runs 4 --threads 2 --quiet --out " + quote(d / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = read_json(d / "out/validation.json");
  EXPECT_EQ(j["seed"], 8);  // [uncertainty] seed 7 + 1
  // Each run drew its own vehicle and wind: the L differ, and each is rebuilt exactly.
  const nlohmann::json& runs = j["run_list"];
  EXPECT_NE(runs[0]["L"], runs[1]["L"]);
  for (const nlohmann::json& w : {j["worst_runs"][0], j["worst_runs"][3]})
    EXPECT_EQ(run_listed(w["reproduce"])["L"].get<double>(), w["L"].get<double>()) << w["reproduce"];
}

TEST(ValidateCli, BadInputExitsTwoAndWritesNothing) {
  TempDir d("validate");
  const std::string job = source_path("data/jobs/quick-pc-p2p.toml");
  const std::string pc = source_path("data/gains/untuned/pc.json");
  struct Case { std::string args, message; };
  const Case cases[] = {
      {"missing.json --job " + job, "missing.json"},
      {pc + " --job missing.toml", "missing.toml"},
      {source_path("data/gains/untuned/wc.json") + " --job " + job,
       "gains are for controller wc, but job"},
      {pc + " --job " + job + " --runs 0", "--runs = 0: expected at least 1"},
      {pc + " --job " + job + " --runs -3", "--runs = -3"},
  };
  for (const Case& c : cases) {
    const auto r = run_quadtune("validate " + c.args + " --out " + quote(d / "out"));
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << c.args;
  }
}

TEST(ValidateCli, HelpNamesTheDefinitions) {
  const auto r = run_quadtune("validate --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* k : {"--job", "--runs", "--seed", "--out", "--threads", "Clopper-Pearson", "diverged"})
    EXPECT_NE(r.out.find(k), std::string::npos) << k;
}

TEST(SimulateValidationRun, RefusesScenarioFlagsAndRunsOutsideTheSet) {
  const std::string job = source_path("data/jobs/quick-pc-p2p.toml");
  struct Case { std::string args, message; };
  const Case cases[] = {
      {"--job " + job + " --validation-run 1 --task helix", "--task cannot be combined with --job"},
      {"--job " + job, "--job needs --validation-run"},
      {"--validation-run 2", "need --job"},
      {"--job " + job + " --validation-run 0", "--validation-run = 0: expected a run between 1 and 200"},
      {"--job " + job + " --validation-run 5 --validation-runs 4", "between 1 and 4"},
      {"--job " + job + " --validation-run 1 --gains " + source_path("data/gains/untuned/sc.json"),
       "gains are for controller sc, but job"},
  };
  for (const Case& c : cases) {
    const auto r = run_quadtune("simulate " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(TuneValidation, EveryTuneEndsWithAValidationOfItsBestGains) {
  TempDir d("tune-validation");
  std::string text = read_file(source_path("data/jobs/quick-pc-p2p.toml"));
  // Smaller: one generation, ten validation runs; the base gains' path made absolute.
  text.replace(text.find("max_generations = 5"), 19, "max_generations = 1");
  text.replace(text.find("\"../gains/untuned/pc.json\""), 26,
               "\"" + source_path("data/gains/untuned/pc.json") + "\"");
  text += "\n[validation]\nruns = 10\nseed = 99\n";
  write_file(d / "job.toml", text);
  const auto r = run_quadtune("tune " + quote(d / "job.toml") + " --threads 2 --quiet --out " +
                              quote(d / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("validation  0 of 10 held-out runs failed"), std::string::npos) << r.out;
  const nlohmann::json best = read_json(d / "run/best.json");
  ASSERT_TRUE(best.contains("validation"));
  const nlohmann::json& v = best["validation"];
  for (const char* k : {"runs", "failures", "failure_upper_95", "median_L", "worst_L",
                        "infeasible_fraction", "seed"})
    EXPECT_TRUE(v.contains(k)) << k;
  EXPECT_EQ(v["runs"], 10);
  EXPECT_EQ(v["seed"], 99);
  const nlohmann::json j = read_json(d / "run/validation.json");
  EXPECT_EQ(j["median_L"], v["median_L"]);
  EXPECT_EQ(testing::xml_problem(read_file(d / "run/validation.html")), "");
  // The listed command reproduces a run of the tuned gains (best.json is a gain set).
  const nlohmann::json& worst = j["worst_runs"][0];
  EXPECT_EQ(run_listed(worst["reproduce"])["L"].get<double>(), worst["L"].get<double>());
  // And `validate` on best.json gives the same result.
  const auto again = run_quadtune("validate " + quote(d / "run/best.json") + " --job " +
                                  quote(d / "job.toml") + " --quiet --json --out " + quote(d / "again"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["median_L"], v["median_L"]);
}

}  // namespace
}  // namespace quadtune
