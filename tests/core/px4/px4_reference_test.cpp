// The px4 closed loop against PX4's own control code flying the x500 defaults
// (tests/core/px4/reference/, computed by PX4 v1.16.2's code compiled as is; docs/px4.md#validation).
// The tolerances are the specification's: float32 round-off decides the last digits, and in the
// long near-steady holds the float32 tilt quantisation lets trajectories part by millimetres.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/params_file.hpp"
#include "core/px4/px4_run.hpp"

namespace quadtune::px4 {
namespace {

nlohmann::json reference(const std::string& name) {
  std::ifstream in(std::string(QUADTUNE_SOURCE_DIR) + "/tests/core/px4/reference/" + name + ".json");
  return nlohmann::json::parse(in);
}

CascadeSettings x500_settings() {
  const ParamsFile file = read_params_file(std::string(QUADTUNE_SOURCE_DIR) + "/data/px4/x500-default.params");
  return cascade_settings(file.params);
}

struct Case {
  std::string file;
  Task task;
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();
  double delay = 0.0;
  double tol_pos = 1e-5, tol_L = 1e-5, tol_J = 1e-5, tol_att = 1e-5;
};

void expect_rel(double got, double want, double tol, const char* what, const std::string& run) {
  const double scale = std::max(std::fabs(want), 1e-12);
  EXPECT_LE(std::fabs(got - want) / scale, tol) << run << " " << what << ": got " << got << ", PX4 " << want;
}

class Px4Reference : public ::testing::TestWithParam<Case> {};

TEST_P(Px4Reference, MetricsAgreeWithPx4sOwnCodeWithinTheStatedTolerance) {
  const Case& c = GetParam();
  const nlohmann::json ref = reference(c.file);
  RunOptions o;
  o.task = c.task;
  o.wind_ned = c.wind;
  o.delay = c.delay;
  const Px4Metrics m = simulate_px4(Airframe{}, x500_settings(), o);
  EXPECT_FALSE(m.diverged);
  EXPECT_DOUBLE_EQ(m.T_flown, ref["T_flown"].get<double>());
  expect_rel(m.hover_thrust, ref["hover_thrust"].get<double>(), 1e-7, "hover_thrust", c.file);
  expect_rel(m.pos_rms, ref["pos_rms"].get<double>(), c.tol_pos, "pos_rms", c.file);
  expect_rel(m.L, ref["L"].get<double>(), c.tol_L, "L", c.file);
  expect_rel(m.J_track, ref["J_track"].get<double>(), c.tol_J, "J_track", c.file);
  expect_rel(m.att_rms_deg, ref["att_rms_deg"].get<double>(), c.tol_att, "att_rms_deg", c.file);
  expect_rel(m.P_wrench_rms, ref["P_wrench_rms"].get<double>(), std::max(c.tol_L, 1e-4), "P_wrench_rms", c.file);
  expect_rel(m.P_copper_mean, ref["P_copper_mean"].get<double>(), 1e-5, "P_copper_mean", c.file);
  expect_rel(m.P_elec_mean, ref["P_elec_mean"].get<double>(), 1e-5, "P_elec_mean", c.file);
  expect_rel(m.pos_max, ref["pos_max"].get<double>(), std::max(c.tol_pos, 1e-5), "pos_max", c.file);
  EXPECT_DOUBLE_EQ(m.alloc_saturated_frac, ref["alloc_saturated_frac"].get<double>());
  if (ref.contains("step_overshoot")) {
    ASSERT_TRUE(m.step_overshoot.has_value());
    expect_rel(*m.step_overshoot, ref["step_overshoot"].get<double>(), 1e-4, "step_overshoot", c.file);
  }
}

INSTANTIATE_TEST_SUITE_P(
    X500Defaults, Px4Reference,
    ::testing::Values(Case{"px4-step", Task::step}, Case{"px4-helix", Task::helix},
                      Case{"px4-helix-wind-2-1-0", Task::helix, Eigen::Vector3d(2, 1, 0)},
                      Case{"px4-step-delay-5ms", Task::step, Eigen::Vector3d::Zero(), 0.005},
                      Case{"px4-hover", Task::hover, Eigen::Vector3d::Zero(), 0.0, 3e-3, 3e-3, 1e-1, 1e-1},
                      Case{"px4-p2p", Task::p2p, Eigen::Vector3d::Zero(), 0.0, 3e-3, 3e-3, 1e-1, 1e-1}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& ch : n)
        if (ch == '-') ch = '_';
      return n;
    });

}  // namespace
}  // namespace quadtune::px4

namespace quadtune::px4 {
namespace {

// PX4's own time series of px4-step (every 10 ms): the trajectory, the rotor speeds and the
// actuator values agree with it at every row, not only in the integrals.
TEST(Px4ReferenceSeries, StepTrajectoryFollowsPx4sRowByRow) {
  std::ifstream in(std::string(QUADTUNE_SOURCE_DIR) + "/tests/core/px4/reference/px4-step.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  std::vector<Px4Sample> ours;
  RunOptions o;
  o.task = Task::step;
  (void)simulate_px4(Airframe{}, x500_settings(), o, [&](const Px4Sample& s) { ours.push_back(s); });
  ASSERT_EQ(ours.size(), rows.size());
  double worst_pos = 0.0, worst_u = 0.0, worst_w = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    ASSERT_NEAR(ours[i].t, r[0], 1e-9);
    worst_pos = std::max(worst_pos, (ours[i].position - Eigen::Vector3d(r[1], r[2], r[3])).norm());
    for (int m = 0; m < 4; ++m) {
      worst_w = std::max(worst_w, std::fabs(ours[i].rotor_speed[m] - r[21 + m]));
      worst_u = std::max(worst_u, std::fabs(ours[i].actuator[m] - r[29 + m]));
    }
  }
  // The specification measured 6e-6 m between two float32 implementations.
  EXPECT_LT(worst_pos, 1e-5) << "largest position difference [m]";
  EXPECT_LT(worst_w, 1e-2) << "largest rotor speed difference [rad/s]";
  EXPECT_LT(worst_u, 1e-4) << "largest actuator difference";
  RecordProperty("worst_position_difference_m", std::to_string(worst_pos));
  std::printf("largest differences: position %.3g m, rotor speed %.3g rad/s, actuator %.3g\n", worst_pos, worst_w, worst_u);
}

}  // namespace
}  // namespace quadtune::px4
