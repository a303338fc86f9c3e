// quadtune validate and simulate --job --validation-run: exit codes, outputs, nothing written
// on bad input, and the listed command reproducing a run's L exactly; every tune ends with a
// validation of its best gains.
#include <gtest/gtest.h>

#include <filesystem>

#include "known_failures_job.hpp"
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
  // Scenario "heavy" (every third run) cannot fly, the others complete.
  testing::known_failures_job_builder().write(d / "job.toml");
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

TEST(TuneValidation, EveryTuneEndsWithAValidationOfItsBestGainsBesideItsBase) {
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
  const nlohmann::json best = read_json(d / "run/best.json");
  ASSERT_TRUE(best.contains("validation"));
  const nlohmann::json& v = best["validation"];
  for (const char* k : {"runs", "failures", "failure_upper_95", "median_L", "worst_L",
                        "infeasible_fraction", "seed", "failure_reasons", "limits", "base", "comparison"})
    EXPECT_TRUE(v.contains(k)) << k;
  EXPECT_EQ(v["runs"], 10);
  EXPECT_EQ(v["seed"], 99);
  EXPECT_EQ(v["limits"]["max_infeasible_fraction"], 0.01);
  EXPECT_EQ(v["limits"]["theorem1"], true);
  const nlohmann::json j = read_json(d / "run/validation.json");
  EXPECT_EQ(j["median_L"], v["median_L"]);
  EXPECT_EQ(j["base"]["median_L"], v["base"]["median_L"]);
  EXPECT_EQ(j["base"]["gains_file"], source_path("data/gains/untuned/pc.json"));
  EXPECT_EQ(testing::xml_problem(read_file(d / "run/validation.html")), "");
  // The listed command reproduces a run of the tuned gains (best.json is a gain set), and the
  // base's of the base gains.
  const nlohmann::json& worst = j["worst_runs"][0];
  EXPECT_EQ(run_listed(worst["reproduce"])["L"].get<double>(), worst["L"].get<double>());
  const nlohmann::json& base_worst = j["base"]["worst_runs"][0];
  EXPECT_EQ(run_listed(base_worst["reproduce"])["L"].get<double>(), base_worst["L"].get<double>());
  // And `validate` on best.json gives the same result.
  const auto again = run_quadtune("validate " + quote(d / "run/best.json") + " --job " +
                                  quote(d / "job.toml") + " --quiet --json --out " + quote(d / "again"));
  const nlohmann::json a = nlohmann::json::parse(again.out);
  EXPECT_EQ(a["median_L"], v["median_L"]);
  EXPECT_EQ(a["base"]["median_L"], v["base"]["median_L"]);
  for (const char* k : {"verdict", "refused", "worse_than_base", "more_failures", "higher_median",
                        "median_L_change"})
    EXPECT_EQ(a["comparison"][k], v["comparison"][k]) << k;

  // Tuned on the nominal plant alone, this set is worse than its base on the perturbed
  // held-out flights (the finding): the closing lines lead with that, in words.
  const double median = v["median_L"], base_median = v["base"]["median_L"];
  const bool worse = median > base_median || v["failures"] > v["base"]["failures"];
  ASSERT_TRUE(worse) << "the case needs a tuned set worse than its base: " << v.dump(2);
  EXPECT_EQ(again.exit_code, 1) << "validate: a set worse than its base does not pass";
  const std::string out = r.out;
  const std::size_t lead = out.find("\n  validation  WORSE THAN THE BASE GAINS: ");
  ASSERT_NE(lead, std::string::npos) << out;
  EXPECT_LT(lead, out.find("best cost")) << "the comparison comes first";
  if (median > base_median) {
    const std::string head = "warning: the tuned gains cost ";
    const std::size_t w = out.find(head);
    ASSERT_NE(w, std::string::npos) << out;
    const std::size_t rest = out.find(" % more than the base gains on held-out perturbed flights; do not fly them", w);
    ASSERT_NE(rest, std::string::npos) << out;
    // The percentage the sentence gives, to its rounding.
    const double said = std::stod(out.substr(w + head.size(), rest - w - head.size()));
    EXPECT_NEAR(said, 100.0 * (median - base_median) / base_median, 0.5) << out;
  }
  if (v["failures"] > v["base"]["failures"])
    EXPECT_NE(out.find("warning: the tuned gains fail " + std::to_string(v["failures"].get<long>()) + " of 10"),
              std::string::npos)
        << out;

  // export refuses it: exit 1, a reason on stderr, nothing on stdout, no file.
  for (const char* format : {"cpp", "json", "ros2", "matlab", "yaml", "csv"}) {
    const fs::path file = d / (std::string("gains.") + format);
    const auto refused = run_quadtune("export " + quote(d / "run/best.json") + " --format " + format +
                                      " --out " + quote(file));
    EXPECT_EQ(refused.exit_code, 1) << format << "\n" << refused.err;
    EXPECT_NE(refused.err.find("refused"), std::string::npos) << refused.err;
    EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
    EXPECT_TRUE(refused.out.empty()) << refused.out;
    EXPECT_FALSE(fs::exists(file)) << format;
  }
  const auto to_stdout = run_quadtune("export " + quote(d / "run/best.json") + " --format cpp");
  EXPECT_EQ(to_stdout.exit_code, 1);
  EXPECT_TRUE(to_stdout.out.empty()) << to_stdout.out;
  // --force writes it, with the verdict, the warning and the note in its header.
  const auto forced = run_quadtune("export " + quote(d / "run/best.json") + " --format cpp --force --out " +
                                   quote(d / "forced.hpp"));
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  const std::string hpp = read_file(d / "forced.hpp");
  const std::string header = hpp.substr(0, hpp.find("#pragma once"));
  EXPECT_NE(header.find("// validation WORSE THAN THE BASE GAINS"), std::string::npos) << header;
  EXPECT_NE(header.find("// warning: the tuned gains"), std::string::npos) << header;
  EXPECT_NE(header.find("// exported with --force"), std::string::npos) << header;
  EXPECT_NE(header.find("base gains"), std::string::npos) << header;
  const auto forced_json = run_quadtune("export " + quote(d / "run/best.json") + " --format json --force");
  ASSERT_EQ(forced_json.exit_code, 0) << forced_json.err;
  const nlohmann::json fj = nlohmann::json::parse(forced_json.out);
  EXPECT_EQ(fj["validation"]["comparison"]["refused"], true);
  EXPECT_EQ(fj["validation"]["exported_with_force"], true);
}

TEST(ExportCli, AGainSetWithoutValidationExportsWithALineSayingSo) {
  const auto r = run_quadtune("export " + source_path("data/gains/paper/pc.json") + " --format matlab");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("% validation: none; this gain set carries no held-out validation"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("kp_x = "), std::string::npos);
}

TEST(ValidateCli, BadValidationValuesExitTwoNamingTheKey) {
  TempDir d("validate");
  struct Case { std::string controller, table, message; };
  const Case cases[] = {
      {"pc", "max_infeasible_fraction = 1.5", "validation.max_infeasible_fraction = 1.5: must be in [0, 1]"},
      {"pc", "max_infeasible_fraction = -0.01", "validation.max_infeasible_fraction = -0.01: must be in [0, 1]"},
      {"pc", "max_infeasible_fraction = \"1 %\"", "validation.max_infeasible_fraction: expected a number"},
      {"pc", "theorem1 = \"yes\"", "validation.theorem1: expected true or false"},
      {"wc", "theorem1 = true", "validation.theorem1: Theorem 1 gives conditions for the PC controller only"},
      {"pc", "max_infeasible = 0.1", "max_infeasible"},
  };
  for (const Case& c : cases) {
    write_file(d / "bad.toml", "name = \"bad\"\n[controller]\nkind = \"" + c.controller +
                                   "\"\n[budget]\nmax_evaluations = 20\n[validation]\n" + c.table + "\n");
    const std::string gains = source_path("data/gains/untuned/" + c.controller + ".json");
    for (const std::string& cmd : {"tune " + quote(d / "bad.toml") + " --out " + quote(d / "out"),
                                   "validate " + gains + " --job " + quote(d / "bad.toml") + " --out " +
                                       quote(d / "out")}) {
      const auto r = run_quadtune(cmd);
      EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
      EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("bad.toml:"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(d / "out")) << cmd;
    }
  }
}

}  // namespace
}  // namespace quadtune
