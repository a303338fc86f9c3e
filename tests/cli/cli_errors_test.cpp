// Bad input gives a message naming the problem and exit code 2 (simulate, check-gains).
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

TEST(SimulateCli, PrintsExactlyOneJsonObjectWithTheDocumentedFields) {
  const auto r = run_quadtune("simulate --controller wc --task p2p --traj T --scenario perturbed --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"controller", "task", "traj", "scenario", "yaw", "feedforward", "actuator", "seed",
                        "rms", "L", "L_rms", "tracking_term", "mech_power_rms", "elec_power_mean",
                        "peak_current", "energy_J", "infeasible_samples", "clipped_samples",
                        "guard_samples", "status", "diverged", "t_end", "steps", "wall_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"ex", "ey", "ez", "ephi", "etheta", "epsi"}) EXPECT_TRUE(j["rms"].contains(k)) << k;
  EXPECT_TRUE(j["guard_samples"].contains("thrust_floor"));
  EXPECT_TRUE(j["guard_samples"].contains("tilt_limit"));
  EXPECT_EQ(j["controller"], "wc");
  EXPECT_EQ(j["scenario"], "perturbed");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["steps"], 25000);
}

TEST(SimulateCli, UnknownControllerTaskOrCaseExitWith2AndNameTheValue) {
  struct Case { std::string args, message; };
  const Case cases[] = {
      {"--controller xx", "--controller = xx: expected pc, wc, mc, sc or px4"},
      {"--task loop", "--task = loop: expected p2p or helix"},
      {"--traj X", "--traj = X: expected NT or T"},
      {"--scenario windy", "--scenario = windy: expected nominal or perturbed"},
      {"--feedforward half", "--feedforward = half: expected full or none"},
      {"--profile mine", "--profile = mine: expected default or paper"},
  };
  for (const Case& c : cases) {
    const auto r = run_quadtune("simulate " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(SimulateCli, AnOutOfRangeValueNamesTheFlagThatSetIt) {
  // The scenario's rules are the job-file schemas'; on the command line they name the flags.
  struct Case { std::string args, message; };
  const Case cases[] = {
      {"--step 0", "--step = 0: must be in (0, 0.1]"},
      {"--delay 0.5", "--delay = 0.5: must be in [0, 0.1]"},
      {"--rotor-tau 0.0001", "--rotor-tau = 1e-04: must be 0 (instant rotors) or >= the step 0.001"},
      {"--wind 1 0 0", "--wind = [1, 0, 0]: wind acts through the drag model"},
      {"--scenario perturbed --initial-attitude-offset 0 2 0",
       "--initial-attitude-offset = [0, 2, 0]: roll and pitch must be in (-pi/2, pi/2)"},
      {"--integrator Euler", "--integrator = Euler: expected bs3, rk4 or dp45"},
  };
  for (const Case& c : cases) {
    const auto r = run_quadtune("simulate " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("scenario."), std::string::npos) << r.err;
  }
}

TEST(SimulateCli, MalformedIncompleteOrNegativeGainFilesExitWith2) {
  TempDir d("gains");
  write_file(d / "syntax.json", "{\"controller\": \"pc\", \"gains\": {");
  write_file(d / "missing.json", R"({"controller": "wc", "gains": {"kpx": 1}})");
  nlohmann::json neg = nlohmann::json::parse(testing::read_file(source_path("data/gains/paper/mc.json")));
  neg["gains"]["kd_y"] = -1;
  write_file(d / "negative.json", neg.dump());
  struct Case { std::string file, controller, needle; };
  const Case cases[] = {
      {"syntax.json", "pc", "syntax.json"},
      {"missing.json", "wc", "gains.kix missing"},
      {"negative.json", "mc", "gains.kd_y = -1: must be a finite number >= 0"},
      {"absent.json", "pc", "absent.json"},
      {"MC_PAPER", "pc", "gains are for controller mc"},
  };
  for (const Case& c : cases) {
    const std::string file = c.file == "MC_PAPER" ? source_path("data/gains/paper/mc.json") : (d / c.file).string();
    const auto r = run_quadtune("simulate --controller " + c.controller + " --gains " + file);
    EXPECT_EQ(r.exit_code, 2) << c.file;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
}

TEST(SimulateCli, WritesTheTimeSeriesCsvOnlyWhenAsked) {
  TempDir d("csv");
  const auto r = run_quadtune("simulate --controller pc --task p2p --traj NT --csv " + (d / "ts.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(d / "ts.csv"));
  EXPECT_FALSE(std::filesystem::exists(d / "ts.csv.tmp"));
  EXPECT_NE(r.out.find("cost L"), std::string::npos);
}

TEST(CheckGainsCli, PaperGainsMeetAllThreeConditionsAndExit0) {
  const auto r = run_quadtune("check-gains --controller pc --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["conditions"].size(), 3u);
  for (const auto& c : j["conditions"]) EXPECT_TRUE(c["met"].get<bool>()) << c.dump();
  EXPECT_TRUE(j["all_met"].get<bool>());
}

TEST(CheckGainsCli, AGainSetBreakingCondition43IsReportedNotMetAndExits1) {
  TempDir d("th1");
  nlohmann::json g = nlohmann::json::parse(testing::read_file(source_path("data/gains/paper/pc.json")));
  g["gains"]["k_phi"] = 1e-4;  // (43): min(K) > e3 / (4 min(Lambda)) = 0.0118
  write_file(d / "weak.json", g.dump());
  const auto r = run_quadtune("check-gains --controller pc --gains " + (d / "weak.json").string() + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["conditions"][0]["met"].get<bool>());
  EXPECT_TRUE(j["conditions"][1]["met"].get<bool>());
  EXPECT_FALSE(j["conditions"][2]["met"].get<bool>());
  const auto text = run_quadtune("check-gains --gains " + (d / "weak.json").string());
  EXPECT_EQ(text.exit_code, 1);
  EXPECT_NE(text.out.find("NOT MET"), std::string::npos);
}

TEST(CheckGainsCli, OtherControllersAreRejectedWithExit2) {
  const auto r = run_quadtune("check-gains --controller sc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("Theorem 1 gives conditions for the PC controller only"), std::string::npos);
}

TEST(CheckGainsCli, AnOutOfRangeConstantNamesItsFlag) {
  const auto r = run_quadtune("check-gains --epsilon2 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--epsilon2 = 0: must be finite and > 0"), std::string::npos) << r.err;
}

TEST(Cli, EveryCommandHasHelp) {
  for (const char* cmd : {"simulate", "reference", "tune", "export", "check-gains", "optimize-test"}) {
    const auto r = run_quadtune(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd;
  }
  const auto v = run_quadtune("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("quadtune"), std::string::npos);
}

}  // namespace
}  // namespace quadtune

namespace quadtune {
namespace {

TEST(ExportCli, Ros2AndMatlabExportsAndABadNodeNameExitsWith2) {
  const std::string gains = testing::source_path("data/gains/untuned/pc.json");
  const auto ros = testing::run_quadtune("export " + gains + " --format ros2 --node /uav1/pid");
  EXPECT_EQ(ros.exit_code, 0) << ros.err;
  EXPECT_NE(ros.out.find("\n/uav1/pid:\n  ros__parameters:\n    controller: \"pc\"\n    gains:\n"),
            std::string::npos)
      << ros.out;
  const auto m = testing::run_quadtune("export " + gains + " --format matlab");
  EXPECT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.out.find("\npc_gains = struct();\n"), std::string::npos) << m.out;
  const auto bad = testing::run_quadtune("export " + gains + " --format ros2 --node 1pid");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--node = 1pid: expected a ROS 2 node name"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

}  // namespace
}  // namespace quadtune
