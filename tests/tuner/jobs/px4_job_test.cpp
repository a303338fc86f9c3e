// A px4 job (docs/px4.md#tuning-jobs): PX4's cascade on an airframe, its gains named by PX4
// parameters within PX4's own ranges, its scenarios the px4 tasks, its uncertainty the
// airframe's fields, the wind and the delay; everything else as every job has it.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/px4/cascade_settings.hpp"
#include "core/px4/px4_gains.hpp"
#include "core/px4/px4_run.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune {
namespace {

JobSpec parse(const std::string& body) {
  return parse_job_text(body + "\n[budget]\nmax_evaluations = 10\n", "px4.toml", ".");
}

std::string error_of(const std::string& body) {
  try {
    (void)parse(body);
  } catch (const JobError& e) {
    return e.what();
  }
  return "";
}

TEST(Px4Job, DefaultsAreTheX500ItsFourTasksAndTheNineteenGainsWithinPx4sRanges) {
  const JobSpec job = parse("[controller]\nkind = \"px4\"\n");
  ASSERT_TRUE(job.px4.has_value());
  EXPECT_EQ(job.controller, ControllerKind::PX4);
  EXPECT_DOUBLE_EQ(job.px4->airframe.mass, px4::Airframe{}.mass);
  ASSERT_EQ(job.px4->scenarios.size(), 4u);
  EXPECT_EQ(job.scenarios.size(), 4u);  // the carriers, one per px4 scenario
  EXPECT_EQ(job.space.names, px4::default_free_gains());
  // MC_ROLLRATE_P's range in PX4 is [0.01, 0.5]; MC_ROLLRATE_I has no maximum: 10 x its base.
  const auto at = [&](const std::string& n) {
    return std::find(job.space.names.begin(), job.space.names.end(), n) - job.space.names.begin();
  };
  EXPECT_DOUBLE_EQ(job.space.lower[at("MC_ROLLRATE_P")], 0.01);
  EXPECT_DOUBLE_EQ(job.space.upper[at("MC_ROLLRATE_P")], 0.5);
  EXPECT_DOUBLE_EQ(job.space.lower[at("MC_ROLLRATE_I")], 0.0);
  EXPECT_NEAR(job.space.upper[at("MC_ROLLRATE_I")], 2.0, 1e-6);
}

TEST(Px4Job, ABoundOutsidePx4sRangeNamesTheKey) {
  const std::string e = error_of(
      "[controller]\nkind = \"px4\"\nfree = [\"MC_ROLLRATE_P\"]\n[controller.bounds]\nMC_ROLLRATE_P = [0.05, 0.9]\n");
  EXPECT_NE(e.find("controller.bounds.MC_ROLLRATE_P"), std::string::npos) << e;
  EXPECT_NE(e.find("above PX4's maximum"), std::string::npos) << e;
}

TEST(Px4Job, KStaysFixedWhileTheGainsItScalesAreFree) {
  const std::string e = error_of("[controller]\nkind = \"px4\"\nfree = [\"MC_ROLLRATE_K\", \"MC_ROLLRATE_P\"]\n");
  EXPECT_NE(e.find("MC_ROLLRATE_K scales"), std::string::npos) << e;
  EXPECT_NE(error_of("[controller]\nkind = \"px4\"\nfree = [\"IMU_GYRO_RATEMAX\"]\n").find("integer parameter"),
            std::string::npos);
}

TEST(Px4Job, ABaseThatEnablesWhatIsNotSimulatedIsRefusedAtTheBaseGainsKey) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "quadtune-px4-job-base";
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "airmode.params");
    out << "1\t1\tMC_AIRMODE\t1\t6\n";
  }
  std::string e;
  try {
    (void)parse_job_text("[controller]\nkind = \"px4\"\nbase_gains = \"airmode.params\"\n[budget]\nmax_evaluations = 10\n",
                         (dir / "job.toml").string(), dir);
  } catch (const JobError& err) {
    e = err.what();
  }
  EXPECT_NE(e.find("controller.base_gains"), std::string::npos) << e;
  EXPECT_NE(e.find("MC_AIRMODE = 1"), std::string::npos) << e;
}

TEST(Px4Job, ThePaperModelsTablesAreRefused) {
  for (const char* t : {"[vehicle]\nm = 1.0\n", "[task]\nkind = \"p2p\"\n", "[cost]\nobjective = \"L\"\n"}) {
    const std::string e = error_of(std::string("[controller]\nkind = \"px4\"\n") + t);
    EXPECT_NE(e.find("a px4 job describes its vehicle in [airframe]"), std::string::npos) << t << e;
  }
}

TEST(Px4Job, ScenariosAndUncertaintyReadThePx4Keys) {
  const JobSpec job = parse(
      "[controller]\nkind = \"px4\"\n"
      "[[scenarios]]\ntask = \"px4-helix\"\nduration = 5\nwind = [2.0, 1.0, 0.0]\nmeasurement_delay = 0.005\n"
      "[uncertainty]\nsamples = 4\nmass = { dist = \"uniform\", rel = 0.2 }\n"
      "tau_up = { dist = \"uniform\", rel = 0.3 }\nwind_y = { dist = \"uniform\", range = [-1.0, 1.0] }\n");
  ASSERT_EQ(job.px4->scenarios.size(), 1u);
  EXPECT_EQ(job.px4->scenarios[0].run.task, px4::Task::helix);
  EXPECT_DOUBLE_EQ(job.px4->scenarios[0].run.duration, 5.0);
  EXPECT_DOUBLE_EQ(job.px4->scenarios[0].run.wind_ned.x(), 2.0);
  EXPECT_DOUBLE_EQ(job.px4->scenarios[0].run.delay, 0.005);
  ASSERT_EQ(job.uncertainty.parameters.size(), 3u);
  EXPECT_DOUBLE_EQ(job.uncertainty.parameters[0].distribution.lower(), 0.8 * px4::Airframe{}.mass);

  const std::string bad = error_of("[controller]\nkind = \"px4\"\n[uncertainty]\nsamples = 2\nm = { dist = \"uniform\", rel = 0.2 }\n");
  EXPECT_NE(bad.find("uncertainty.m"), std::string::npos) << bad;
  EXPECT_NE(bad.find("mass"), std::string::npos) << bad;  // the keys a px4 job has
  const std::string delay = error_of("[controller]\nkind = \"px4\"\n[[scenarios]]\ntask = \"px4-step\"\nmeasurement_delay = 0.0007\n");
  EXPECT_NE(delay.find("whole number of plant steps"), std::string::npos) << delay;
}

// The objective of a px4 job is each case's L from the px4 run itself, averaged over the cases:
// no second model in between.
TEST(Px4Job, TheObjectiveIsTheMeanOfThePx4RunsL) {
  const JobSpec job = parse(
      "[controller]\nkind = \"px4\"\nfree = [\"MC_ROLLRATE_P\"]\n"
      "[[scenarios]]\ntask = \"px4-step\"\nduration = 2\n[[scenarios]]\ntask = \"px4-helix\"\nduration = 2\n");
  TuningObjective objective(job, 1);
  Eigen::VectorXd p(1);
  p << 0.15;
  const double cost = objective.cost_of_params(p);
  const px4::CascadeSettings s = px4::cascade_settings(px4::x500_params());
  double sum = 0.0;
  for (px4::Task t : {px4::Task::step, px4::Task::helix}) {
    px4::RunOptions o;
    o.task = t;
    o.duration = 2.0;
    sum += px4::simulate_px4(px4::Airframe{}, s, o).L;
  }
  EXPECT_DOUBLE_EQ(cost, sum / 2.0);
}

TEST(Px4Job, CostsDoNotDependOnTheThreadCount) {
  const JobSpec job = parse(
      "[controller]\nkind = \"px4\"\nfree = [\"MC_ROLLRATE_P\", \"MPC_XY_P\"]\n"
      "[[scenarios]]\ntask = \"px4-step\"\nduration = 2\n"
      "[uncertainty]\nsamples = 3\nmass = { dist = \"uniform\", rel = 0.2 }\n");
  TuningObjective one(job, 1), two(job, 2);
  std::vector<Eigen::VectorXd> points = {Eigen::Vector2d(0.2, 0.3), Eigen::Vector2d(0.7, 0.9),
                                         Eigen::Vector2d(0.5, 0.5)};
  std::vector<double> a, b;
  one.evaluate(points, a);
  two.evaluate(points, b);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace quadtune

namespace quadtune {
namespace {

// The thread back-end flies a scenario's cases in the px4 lanes; one case alone (cost_of_params)
// takes the scalar path. With gusts, wind and delay drawn per case, both give the same bits.
TEST(Px4Job, TheLanesGiveTheScalarPathsCostsWithGustsWindAndDelay) {
  const JobSpec job = parse(
      "[controller]\nkind = \"px4\"\nfree = [\"MC_ROLLRATE_P\", \"MPC_XY_P\"]\n"
      "[[scenarios]]\ntask = \"px4-helix\"\nduration = 2\n"
      "[uncertainty]\nsamples = 5\nmass = { dist = \"uniform\", rel = 0.2 }\n"
      "wind_x = { dist = \"uniform\", range = [-2.0, 2.0] }\n"
      "measurement_delay = { dist = \"uniform\", range = [0.0, 0.005] }\n"
      "turbulence = { dist = \"uniform\", range = [0.0, 6.0] }\n");
  TuningObjective objective(job, 1);
  const std::vector<Eigen::VectorXd> points = {Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d(0.8, 0.2)};
  std::vector<double> costs;
  objective.evaluate(points, costs);
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_EQ(costs[i], objective.cost_of_params(job.space.to_params(points[i]))) << i;
}

}  // namespace
}  // namespace quadtune

namespace quadtune {
namespace {

// Every airframe field is an [uncertainty] key: the hubs' coordinates too, relative to the
// airframe's own, each case flying its drawn rotor.
TEST(Px4Job, TheRotorPositionsAreUncertaintyKeys) {
  const JobSpec job = parse(
      "[controller]\nkind = \"px4\"\nfree = [\"MC_ROLLRATE_P\"]\n[[scenarios]]\ntask = \"px4-step\"\nduration = 1\n"
      "[uncertainty]\nsamples = 4\nrotor1_x = { dist = \"uniform\", rel = 0.1 }\nrotor3_z = { dist = \"uniform\", range = [-0.07, -0.05] }\n");
  ASSERT_EQ(job.uncertainty.parameters.size(), 2u);
  EXPECT_DOUBLE_EQ(job.uncertainty.parameters[0].distribution.lower(), 0.9 * 0.174);
  const CaseSet cs = CaseSet::for_tuning(job);
  ASSERT_EQ(cs.size(), 4u);
  for (const ScenarioCase& c : cs.cases()) {
    ASSERT_NE(c.px4, nullptr);
    EXPECT_GE(c.px4->airframe.rotors[0].position.x(), 0.9 * 0.174);
    EXPECT_LE(c.px4->airframe.rotors[0].position.x(), 1.1 * 0.174);
    EXPECT_GE(c.px4->airframe.rotors[2].position.z(), -0.07);
    EXPECT_LE(c.px4->airframe.rotors[2].position.z(), -0.05);
    EXPECT_DOUBLE_EQ(c.px4->airframe.rotors[1].position.x(), px4::Airframe{}.rotors[1].position.x());
  }
  EXPECT_NE(cs.cases()[0].px4->airframe.rotors[0].position.x(), cs.cases()[1].px4->airframe.rotors[0].position.x());
}

}  // namespace
}  // namespace quadtune
