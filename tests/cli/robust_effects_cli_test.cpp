// The effects' [uncertainty] keys through the executable: a job drawing them validates and its
// listed command rebuilds a drawn run exactly; a key whose distribution reaches a value the
// simulation cannot run exits 2 naming file, key, value and what was expected, writing
// nothing; the validation's runs show progress on stderr (plain lines when it is not a
// terminal, as here), for `validate` and at the end of `tune`.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_support.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

std::string effects_job(const std::string& uncertainty) {
  return "name = \"effects\"\n[controller]\nkind = \"pc\"\n[task]\nkind = \"p2p\"\ntraj = \"T\"\n"
         "[[scenarios]]\nlabel = \"perturbed\"\nplant = \"perturbed\"\n"
         "[uncertainty]\nsamples = 4\nseed = 3\n" + uncertainty +
         "[optimizer]\nalgorithm = \"csa\"\nnests = 5\n[budget]\nmax_generations = 1\n"
         "[validation]\nruns = 6\n";
}

const char* kMild =
    "rotor_time_constant = { dist = \"uniform\", range = [0.002, 0.004] }\n"
    "measurement_delay = { dist = \"list\", values = [0.001, 0.002] }\n"
    "turbulence = { dist = \"uniform\", range = [1, 3] }\n"
    "initial_x = { dist = \"uniform\", range = [-0.05, 0.05] }\n"
    "initial_phi = { dist = \"normal\", mean = 0, sd = 0.01 }\n";

TEST(RobustEffectsCli, ADrawnRunIsRebuiltByItsListedCommandAndProgressIsShown) {
  TempDir d("effects");
  write_file(d / "job.toml", effects_job(kMild));
  const auto r = run_quadtune("validate " + source_path("data/gains/untuned/pc.json") + " --job " +
                              quote(d / "job.toml") + " --threads 2 --out " + quote(d / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Not a terminal: plain lines, the first at once and the last; the job's base gains (the
  // paper's) fly the same six draws in the same pass.
  EXPECT_NE(r.err.find("validate effects: 0/12 runs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("validate effects: 12/12 runs"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(read_file(d / "out/validation.json"));
  const nlohmann::json& runs = j["run_list"];
  EXPECT_NE(runs[0]["L"], runs[1]["L"]);
  const nlohmann::json& w = j["worst_runs"][0];
  const std::string cmd = w["reproduce"].get<std::string>();
  const auto again = run_quadtune(cmd.substr(std::string("quadtune ").size()) + " --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json sim = nlohmann::json::parse(again.out);
  EXPECT_EQ(sim["L"].get<double>(), w["L"].get<double>()) << cmd;
  // It says what it drew.
  const nlohmann::json& drawn = sim["drawn"];
  EXPECT_GE(drawn["rotor_time_constant"].get<double>(), 0.002);
  EXPECT_LE(drawn["rotor_time_constant"].get<double>(), 0.004);
  EXPECT_TRUE(drawn["measurement_delay"] == 0.001 || drawn["measurement_delay"] == 0.002);
  EXPECT_TRUE(drawn.contains("turbulence_seed"));
  EXPECT_TRUE(drawn.contains("initial_phi"));
}

TEST(RobustEffectsCli, TuneShowsTheValidationsProgressUnlessQuiet) {
  TempDir d("effects");
  write_file(d / "job.toml", effects_job(kMild));
  const auto r = run_quadtune("tune " + quote(d / "job.toml") + " --threads 2 --out " + quote(d / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Six runs of the tuned gains and six of the base gains.
  EXPECT_NE(r.err.find("tune effects: validation 0/12 runs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tune effects: validation 12/12 runs"), std::string::npos) << r.err;
  const auto q = run_quadtune("tune " + quote(d / "job.toml") + " --threads 2 --quiet --out " +
                              quote(d / "quiet"));
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_TRUE(q.err.empty()) << q.err;
}

TEST(RobustEffectsCli, AnImpossibleDrawExitsTwoNamingTheKeyAndWritesNothing) {
  TempDir d("effects");
  struct Case { std::string key, value, expected; };
  const Case cases[] = {
      {"rotor_time_constant = { dist = \"normal\", mean = 0.02, sd = 0.01 }\n", "reaches -0.01",
       "must be a finite number >= 0"},
      {"rotor_time_constant = { dist = \"uniform\", range = [0.0002, 0.01] }\n", "reaches 0.0002",
       ">= the step"},
      {"measurement_delay = { dist = \"list\", values = [0, 0.3] }\n", "reaches 0.3", "[0, 0.1] s"},
      {"initial_phi = { dist = \"uniform\", range = [0, 1.6] }\n", "reaches 1.6", "(-pi/2, pi/2)"},
  };
  for (const Case& c : cases) {
    write_file(d / "job.toml", effects_job(c.key));
    const std::string key = "uncertainty." + c.key.substr(0, c.key.find(' '));
    for (const std::string& cmd :
         {"tune " + quote(d / "job.toml") + " --out " + quote(d / "out"),
          "validate " + source_path("data/gains/untuned/pc.json") + " --job " +
              quote(d / "job.toml") + " --out " + quote(d / "out")}) {
      const auto r = run_quadtune(cmd);
      EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
      for (const std::string& part : {(d / "job.toml").string(), key, c.value, c.expected})
        EXPECT_NE(r.err.find(part), std::string::npos) << part << "\n" << r.err;
      EXPECT_FALSE(fs::exists(d / "out")) << cmd;
    }
  }
}

}  // namespace
}  // namespace quadtune
