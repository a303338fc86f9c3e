// The px4 controller from the command line (docs/px4.md#simulate): one run of PX4's cascade on
// the x500 reports the specification's metrics under their names, and what does not apply to
// it is refused with exit 2.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace quadtune::testing {
namespace {

TEST(Px4Cli, SimulateReportsTheSpecificationsMetricsForTheX500Step) {
  const CommandResult r = run_quadtune("simulate --controller px4 --airframe x500 --gains '" +
                                       source_path("data/px4/x500-default.params") + "' --task px4-step --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"pos_rms", "pos_max", "att_rms_deg", "J_track", "P_wrench_rms", "P_copper_mean",
                          "P_elec_mean", "L", "t_settle_5cm", "step_overshoot", "alloc_saturated_frac", "diverged",
                          "t_div"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["params_set"], 194);
  EXPECT_EQ(j["params_unknown"], 0);
  // PX4's own code gives L = 25.1550098 (tests/core/px4/reference/px4-step.json).
  EXPECT_NEAR(j["L"].get<double>(), 25.1550098, 25.1550098 * 1e-5);
  EXPECT_FALSE(j["diverged"].get<bool>());
}

TEST(Px4Cli, StepOvershootIsReportedForTheStepOnly) {
  const CommandResult r = run_quadtune("simulate --controller px4 --task px4-hover --duration 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.contains("step_overshoot"));
  EXPECT_DOUBLE_EQ(j["T"].get<double>(), 2.0);
}

TEST(Px4Cli, WindAndDelayAreTakenAsTheOtherControllersTakeThem) {
  const CommandResult calm = run_quadtune("simulate --controller px4 --task px4-helix --duration 3 --json");
  const CommandResult windy =
      run_quadtune("simulate --controller px4 --task px4-helix --duration 3 --wind 2 1 0 --delay 0.005 --json");
  ASSERT_EQ(calm.exit_code, 0) << calm.err;
  ASSERT_EQ(windy.exit_code, 0) << windy.err;
  const nlohmann::json a = nlohmann::json::parse(calm.out), b = nlohmann::json::parse(windy.out);
  EXPECT_EQ(b["wind_ned"], nlohmann::json::array({2.0, 1.0, 0.0}));
  EXPECT_DOUBLE_EQ(b["delay"].get<double>(), 0.005);
  EXPECT_NE(a["pos_rms"].get<double>(), b["pos_rms"].get<double>());
}

TEST(Px4Cli, OptionsThatMeanNothingForPx4TasksAreRefused) {
  for (const char* flag : {"--traj NT", "--profile paper", "--yaw steps", "--task p2p", "--rotor-tau 0.02"}) {
    const CommandResult r = run_quadtune(std::string("simulate --controller px4 ") + flag);
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(flag).substr(0, std::string(flag).find(' '))), std::string::npos) << r.err;
  }
  const CommandResult paper = run_quadtune("simulate --controller pc --airframe x500");
  EXPECT_EQ(paper.exit_code, 2);
  EXPECT_NE(paper.err.find("--controller px4"), std::string::npos) << paper.err;
}

TEST(Px4Cli, ABadParamsFileExitsTwoNamingTheLine) {
  TempDir dir("px4-bad");
  write_file(dir / "bad.params", "# Onboard parameters\n1\t1\tMC_ROLLRATE_P\t0.2\n");
  const CommandResult r = run_quadtune("simulate --controller px4 --gains '" + (dir / "bad.params").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.params:2"), std::string::npos) << r.err;
}

TEST(Px4Cli, AirframesListsTheX500) {
  const CommandResult r = run_quadtune("airframes --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("x500"), std::string::npos);
  const CommandResult toml = run_quadtune("airframes x500 --toml");
  ASSERT_EQ(toml.exit_code, 0) << toml.err;
  EXPECT_NE(toml.out.find("preset = \"x500\""), std::string::npos) << toml.out;
}

}  // namespace
}  // namespace quadtune::testing
