// A px4 job through every command that takes a controller besides `tune` and `simulate`
// (issue 27): `validate` with a best.json or a QGroundControl .params file as the gains,
// `evaluate` with PX4's parameters as the free gains, and `submit` + `worker` + `results` and
// the dashboard's job page, which offers the files PX4 loads. One small job, tuned once per
// build (shared_run), is the reference every command is held to.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/px4/params_file.hpp"
#include "service/dashboard_api.hpp"
#include "service/job_store.hpp"
#include "test_support.hpp"

namespace quadtune::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

// Four of PX4's parameters over three draws of mass, wind and delay on a 2 s step: the whole
// tuning, validation included, takes well under a second.
constexpr const char* kJob = R"(name = "px4-commands"
seed = 3
[controller]
kind = "px4"
free = ["MC_ROLLRATE_P", "MC_PITCHRATE_P", "MPC_XY_P", "MPC_XY_VEL_P_ACC"]
[airframe]
preset = "x500"
[[scenarios]]
task = "px4-step"
duration = 2
[uncertainty]
samples = 3
seed = 5
mass = { dist = "uniform", rel = 0.2 }
wind_x = { dist = "uniform", range = [-1.0, 1.0] }
measurement_delay = { dist = "uniform", range = [0.0, 0.005] }
[optimizer]
algorithm = "cmaes"
[budget]
max_evaluations = 24
[validation]
runs = 10
)";

/// A path quoted for the shell run_quadtune hands its arguments to.
std::string sh(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  return s += "'";
}

json read_json(const fs::path& p) { return json::parse(read_file(p)); }

/// The job file and its tuned run (run/best.json, run/validation.json), shared by the tests.
fs::path tuned_dir() {
  return shared_run("px4-commands-tune", {{}, kJob}, [](const fs::path& d) {
    write_file(d / "job.toml", kJob);
    const CommandResult r = run_quadtune("tune " + sh(d / "job.toml") + " --out " + sh(d / "run") + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  });
}

/// A .params file setting `name` to `value` (every other parameter keeps the x500's value).
fs::path params_file(const TempDir& dir, const std::string& name, const std::string& value) {
  const fs::path p = dir / (name + ".params");
  write_file(p, "1\t1\t" + name + "\t" + value + "\t9\n");
  return p;
}

TEST(Px4Validate, ABestJsonAndItsParamsExportRepeatTheTuningsValidation) {
  const fs::path d = tuned_dir();
  const json tuned = read_json(d / "run" / "validation.json");
  TempDir dir("px4-validate");

  const CommandResult r = run_quadtune("validate " + sh(d / "run" / "best.json") + " --job " +
                                       sh(d / "job.toml") + " --out " + sh(dir / "best") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("px4 gains"));
  EXPECT_THAT(r.out, HasSubstr("against its base gains (x500, PX4's boot values): no run failed"));
  const json v = read_json(dir / "best" / "validation.json");
  EXPECT_EQ(v["controller"], "px4");
  // The same runs from the same seed as the tuning's closing validation: the same figures.
  EXPECT_EQ(v["runs"], tuned["runs"]);
  EXPECT_EQ(v["median_L"].get<double>(), tuned["median_L"].get<double>());
  EXPECT_EQ(v["base"]["median_L"].get<double>(), tuned["base"]["median_L"].get<double>());

  // The file QGroundControl would load holds the tuned values in float32, which is what the
  // runs flew: validating it is validating best.json.
  const fs::path exported = dir / "tuned.params";
  const CommandResult e = run_quadtune("export " + sh(d / "run" / "best.json") +
                                       " --format px4-params --out " + sh(exported));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const CommandResult p = run_quadtune("validate " + sh(exported) + " --job " + sh(d / "job.toml") +
                                       " --out " + sh(dir / "params") + " --quiet");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const json vp = read_json(dir / "params" / "validation.json");
  EXPECT_EQ(vp["median_L"].get<double>(), v["median_L"].get<double>());
  EXPECT_EQ(vp["worst_L"].get<double>(), v["worst_L"].get<double>());
}

TEST(Px4Validate, ParametersWorseThanTheDefaultsExitOne) {
  const fs::path d = tuned_dir();
  TempDir dir("px4-worse");
  // The velocity gain at the top of PX4's range: no run fails, but on the same draws it costs
  // more than PX4's defaults.
  const CommandResult worse = run_quadtune("validate " + sh(params_file(dir, "MPC_XY_VEL_P_ACC", "5.0")) +
                                           " --job " + sh(d / "job.toml") + " --out " + sh(dir / "w") + " --quiet");
  EXPECT_EQ(worse.exit_code, 1) << worse.err;
  EXPECT_THAT(worse.out, HasSubstr("do NOT fly them"));
  EXPECT_THAT(worse.out, HasSubstr("WORSE THAN THE BASE GAINS: 0 of 10 held-out runs failed"));
}

TEST(Px4Validate, AFailedRunIsListedWithTheCommandThatRebuildsIt) {
  const fs::path d = tuned_dir();
  TempDir dir("px4-failed");
  // A roll-rate D gain five times the top of PX4's range (its default is 0.003) drives the
  // motors against their limits: every run asks for currents they cannot give.
  const fs::path gains = params_file(dir, "MC_ROLLRATE_D", "0.05");
  const CommandResult r = run_quadtune("validate " + sh(gains) + " --job " + sh(d / "job.toml") +
                                       " --out " + sh(dir / "v") + " --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const json v = read_json(dir / "v" / "validation.json");
  EXPECT_EQ(v["failures"], 10);
  EXPECT_EQ(v["failure_reasons"]["infeasible_current"], 10);
  ASSERT_FALSE(v["failed_runs"].empty());
  const json& failed = v["failed_runs"][0];
  const std::string command = failed["reproduce"];
  ASSERT_EQ(command.rfind("quadtune simulate ", 0), 0u) << command;
  // The listed command alone flies that run to the same L (the temp paths hold no spaces).
  const CommandResult again = run_quadtune(command.substr(std::string("quadtune ").size()) + " --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const json s = json::parse(again.out);
  EXPECT_EQ(s["L"].get<double>(), failed["L"].get<double>());
  EXPECT_EQ(s["drawn"]["mass"].get<double>(), failed["mass"].get<double>());
}

TEST(Px4Validate, GainsOfAnotherControllerOrNoPx4ParameterExitTwoAndWriteNothing) {
  const fs::path d = tuned_dir();
  TempDir dir("px4-bad-gains");
  const fs::path out = dir / "out";
  const std::string pc = source_path("data/gains/paper/pc.json");
  const CommandResult a = run_quadtune("validate " + sh(pc) + " --job " + sh(d / "job.toml") + " --out " + sh(out));
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_THAT(a.err, HasSubstr(pc + ": gains are for controller pc, but job " + (d / "job.toml").string() + " tunes px4"));

  const fs::path px4 = params_file(dir, "MPC_XY_P", "0.9");
  const std::string pc_job = source_path("data/jobs/quick-pc-p2p.toml");
  const CommandResult b = run_quadtune("validate " + sh(px4) + " --job " + sh(pc_job) + " --out " + sh(out));
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_THAT(b.err, HasSubstr(px4.string() + ": gains are for controller px4, but job " + pc_job + " tunes pc"));

  const fs::path ardupilot = dir / "copter.params";
  write_file(ardupilot, "1\t1\tATC_RAT_RLL_P\t0.135\t9\n");
  const CommandResult c = run_quadtune("validate " + sh(ardupilot) + " --job " + sh(d / "job.toml") + " --out " + sh(out));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_THAT(c.err, HasSubstr("no PX4 parameter in it"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(Px4Evaluate, TheTunedAndTheBaseValuesCostWhatTheTuningFound) {
  const fs::path d = tuned_dir();
  const json best = read_json(d / "run" / "best.json");
  const std::string job = sh(d / "job.toml");

  const CommandResult space = run_quadtune("evaluate --job " + job + " --space");
  ASSERT_EQ(space.exit_code, 0) << space.err;
  const json s = json::parse(space.out);
  ASSERT_EQ(s.size(), best["free"].size());
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_EQ(s[i]["name"], best["free"][i]);

  // The tuned values by name, the base values as an array in --space's order.
  json tuned_line = {{"gains", json::object()}, {"id", "tuned"}};
  json base_line = json::array();
  for (const auto& n : best["free"]) {
    tuned_line["gains"][n.get<std::string>()] = best["gains"][n.get<std::string>()];
    base_line.push_back(best["base_values"][n.get<std::string>()]);
  }
  TempDir dir("px4-evaluate");
  write_file(dir / "in.jsonl", tuned_line.dump() + "\n" + base_line.dump() + "\n");
  const CommandResult r = run_quadtune("evaluate --job " + job + " --input " + sh(dir / "in.jsonl"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<json> answers;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);) answers.push_back(json::parse(l));
  ASSERT_EQ(answers.size(), 2u) << r.out;
  EXPECT_EQ(answers[0]["id"], "tuned");
  // PX4 holds float32 values, so the unit cube's last bits vanish: the cost is the tuning's.
  EXPECT_EQ(answers[0]["cost"].get<double>(), best["cost"].get<double>());
  EXPECT_EQ(answers[1]["cost"].get<double>(), best["base_cost"].get<double>());
  ASSERT_EQ(answers[0]["cases"].size(), 3u);  // one per uncertainty draw
  EXPECT_EQ(answers[0]["cases"][0]["label"], "px4-step draw 1");
  EXPECT_EQ(answers[0]["cases"][0]["scenario"], "px4-step");
  EXPECT_GT(answers[0]["cases"][0]["peak_current"].get<double>(), 0.0);
}

TEST(Px4Evaluate, AnswersDoNotDependOnTheChunkOrTheThreads) {
  const fs::path d = tuned_dir();
  TempDir dir("px4-chunks");
  write_file(dir / "in.jsonl", "[0.15, 0.15, 0.95, 1.8]\n[0.2, 0.1, 0.5, 3.0]\n[0.05, 0.3, 1.5, 1.3]\n");
  const std::string args = "evaluate --job " + sh(d / "job.toml") + " --input " + sh(dir / "in.jsonl");
  const CommandResult whole = run_quadtune(args + " --threads 2");
  const CommandResult one_by_one = run_quadtune(args + " --chunk 1 --threads 1");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  ASSERT_EQ(one_by_one.exit_code, 0) << one_by_one.err;
  EXPECT_EQ(whole.out, one_by_one.out);
}

TEST(Px4Evaluate, AValueOutsidePx4sRangeExitsTwoNamingTheLine) {
  const fs::path d = tuned_dir();
  TempDir dir("px4-range");
  const fs::path in = dir / "in.jsonl";
  write_file(in, "[0.15, 0.15, 0.95, 1.8]\n[0.15, 0.15, 0.95, 9]\n");
  const CommandResult r = run_quadtune("evaluate --job " + sh(d / "job.toml") + " --input " + sh(in));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(in.string() + ":2: gain MPC_XY_VEL_P_ACC = 9: outside the job's bounds [1.2, 5]"));
  EXPECT_TRUE(r.out.empty()) << r.out;  // one chunk: nothing of it written
}

TEST(Px4Service, AWorkerRunsASubmittedJobAndTheDashboardOffersPx4sFiles) {
  const fs::path d = tuned_dir();
  const json tuned = read_json(d / "run" / "best.json");
  TempDir dir("px4-service");
  const std::string state = " --state " + sh(dir / "state");
  const CommandResult submit = run_quadtune("submit " + sh(d / "job.toml") + state);
  ASSERT_EQ(submit.exit_code, 0) << submit.err;
  EXPECT_EQ(submit.out, "1\n");
  const CommandResult worker = run_quadtune("worker --once --threads 2" + state);
  ASSERT_EQ(worker.exit_code, 0) << worker.err;
  EXPECT_THAT(worker.err, HasSubstr("job 1 'px4-commands': done"));

  const json status = json::parse(run_quadtune("status 1 --json" + state).out);
  EXPECT_EQ(status["status"], "done");
  EXPECT_EQ(status["validation"]["comparison"]["verdict"], "passed");

  // The worker's run is the run `tune` made: same seed, same job, any thread count.
  auto store = JobStore::open(dir / "state" / "jobs.sqlite3", false);
  const auto job = store.get(1);
  ASSERT_TRUE(job);
  const json best = read_json(fs::path(job->result_dir) / "best.json");
  EXPECT_EQ(best["cost"].get<double>(), tuned["cost"].get<double>());
  EXPECT_EQ(best["gains"], tuned["gains"]);

  // The job page: the px4 controller, its result, and downloads with PX4's two formats.
  const auto page = job_detail_json(store, 1, 0.0);
  ASSERT_TRUE(page);
  const json& p = *page;
  EXPECT_TRUE(p["problems"].empty()) << p["problems"];
  EXPECT_EQ(p["controller"], "px4");
  EXPECT_EQ(p["best"]["cost"].get<double>(), tuned["cost"].get<double>());
  EXPECT_EQ(p["best"]["base_cost"].get<double>(), tuned["base_cost"].get<double>());
  EXPECT_EQ(p["verdict"]["comparison"]["verdict"], "passed");
  EXPECT_TRUE(p["export_refused"].is_null());
  std::vector<std::string> free, downloads;
  for (const auto& g : p["gains"])
    if (g["free"].get<bool>()) free.push_back(g["name"]);
  EXPECT_THAT(free, ::testing::UnorderedElementsAre("MC_ROLLRATE_P", "MC_PITCHRATE_P", "MPC_XY_P", "MPC_XY_VEL_P_ACC"));
  // Only the tuned parameters are listed: the other 190 are settings the run did not change.
  EXPECT_EQ(p["gains"].size(), 4u);
  for (const auto& dl : p["downloads"]) downloads.push_back(dl["label"]);
  EXPECT_THAT(downloads, ::testing::ElementsAre("best.json", "json", "csv", "yaml", "cpp", "ros2", "matlab",
                                                "px4-params", "px4-shell", "history.csv"));

  // What the page's px4-params link serves is what `export` and `results --export` print: the
  // four tuned rows, in float32, with the verdict in the header.
  const auto params = job_download(*job, "export/px4-params");
  ASSERT_TRUE(params);
  EXPECT_TRUE(params->refused.empty()) << params->refused;
  EXPECT_EQ(params->filename, "px4-commands-tuned.params");
  const px4::ParamsFile file = px4::read_params_text(params->body, "download");
  EXPECT_EQ(file.params_set, 4);
  for (const auto& n : tuned["free"])
    EXPECT_EQ(file.params.real(n.get<std::string>()), static_cast<float>(tuned["gains"][n.get<std::string>()].get<double>())) << n;
  EXPECT_THAT(params->body, HasSubstr("# job: px4-commands\n"));
  EXPECT_THAT(params->body, HasSubstr("# validation passed: "));
  const CommandResult results = run_quadtune("results 1 --export px4-params" + state);
  ASSERT_EQ(results.exit_code, 0) << results.err;
  EXPECT_EQ(results.out, params->body);
  const CommandResult exported = run_quadtune("export " + sh(fs::path(job->result_dir) / "best.json") + " --format px4-params");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(exported.out, params->body);

  const auto shell = job_download(*job, "export/px4-shell");
  ASSERT_TRUE(shell);
  EXPECT_TRUE(shell->refused.empty()) << shell->refused;
  EXPECT_EQ(shell->filename, "px4-commands-tuned-px4-shell.txt");
  EXPECT_THAT(shell->body, HasSubstr("param set MC_ROLLRATE_P "));
  EXPECT_EQ(run_quadtune("results 1 --export px4-shell" + state).out, shell->body);
}

}  // namespace
}  // namespace quadtune::testing
