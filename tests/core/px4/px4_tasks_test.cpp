#include "core/px4/tasks.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace quadtune::px4 {
namespace {

constexpr double pi = std::numbers::pi;

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << what << " [" << i << "]";
}

bool all_nan(const Eigen::Vector3d& v) { return std::isnan(v[0]) && std::isnan(v[1]) && std::isnan(v[2]); }

TEST(Px4Tasks, NamesReadBackAndOtherNamesAreRefused) {
  ASSERT_EQ(all_tasks().size(), 4u);
  EXPECT_EQ(task_name(Task::hover), "px4-hover");
  EXPECT_EQ(task_name(Task::step), "px4-step");
  EXPECT_EQ(task_name(Task::p2p), "px4-p2p");
  EXPECT_EQ(task_name(Task::helix), "px4-helix");
  for (Task t : all_tasks()) EXPECT_EQ(parse_task(task_name(t)), t);
  EXPECT_EQ(parse_task("PX4-Helix"), Task::helix);  // ASCII case ignored, as every name
  EXPECT_EQ(parse_task("helix"), std::nullopt);
  EXPECT_EQ(parse_task(""), std::nullopt);
}

TEST(Px4Tasks, DurationsAndStartsAreSection9s) {
  EXPECT_EQ(default_duration(Task::hover), 10.0);
  EXPECT_EQ(default_duration(Task::step), 6.0);
  EXPECT_EQ(default_duration(Task::p2p), 15.0);
  EXPECT_EQ(default_duration(Task::helix), 15.0);
  EXPECT_EQ(task_start(Task::hover).position, Eigen::Vector3d(0.5, 0, -2));
  EXPECT_DOUBLE_EQ(task_start(Task::hover).yaw, pi / 18);
  EXPECT_EQ(task_start(Task::step).position, Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(task_start(Task::step).yaw, 0.0);
  EXPECT_EQ(task_start(Task::p2p).position, Eigen::Vector3d::Zero());
  EXPECT_EQ(task_start(Task::helix).position, Eigen::Vector3d::Zero());
}

TEST(Px4Tasks, HoverHoldsTwoMetresWithoutFeedForward) {
  for (double t : {0.0, 3.0, 10.0, 50.0}) {
    const Setpoint s = task_setpoint(Task::hover, t);
    EXPECT_EQ(s.position, Eigen::Vector3d(0, 0, -2));
    EXPECT_TRUE(all_nan(s.velocity));
    EXPECT_TRUE(all_nan(s.acceleration));
    EXPECT_EQ(s.yaw, 0.0);
    EXPECT_TRUE(std::isnan(s.yaw_rate));
  }
}

TEST(Px4Tasks, StepJumpsOneMetreNorthAtOneSecond) {
  EXPECT_EQ(task_setpoint(Task::step, 0.0).position, Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(task_setpoint(Task::step, std::nextafter(1.0, 0.0)).position, Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(task_setpoint(Task::step, 1.0).position, Eigen::Vector3d(1, 0, -2));
  EXPECT_EQ(task_reference(Task::step, 0.99975), Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(task_reference(Task::step, 1.00025), Eigen::Vector3d(1, 0, -2));
  const Setpoint s = task_setpoint(Task::step, 2.0);
  EXPECT_TRUE(all_nan(s.velocity));
  EXPECT_TRUE(all_nan(s.acceleration));
  EXPECT_TRUE(std::isnan(s.yaw_rate));
}

TEST(Px4Tasks, PointToPointIsHalfwayAtFiveSecondsAtItsPeakSpeed) {
  const Setpoint s = task_setpoint(Task::p2p, 5.0);
  expect_near(s.position, {0.5, 0.5, -0.5}, 1e-15, "p");
  // sigma'(1/2) = 30/4 - 60/8 + 30/16 = 1.875, over the 10 s move.
  expect_near(s.velocity, {0.1875, 0.1875, -0.1875}, 1e-15, "v");
  expect_near(s.acceleration, Eigen::Vector3d::Zero(), 1e-15, "a");  // sigma''(1/2) = 0
  EXPECT_EQ(s.yaw, 0.0);
  EXPECT_EQ(s.yaw_rate, 0.0);
  // sigma''(1/4) = 15 - 11.25 + 1.875 = 5.625, over (10 s)^2.
  expect_near(task_setpoint(Task::p2p, 2.5).acceleration, {0.05625, 0.05625, -0.05625}, 1e-15, "a(2.5)");
}

TEST(Px4Tasks, PointToPointStartsAtRestAndHoldsTheGoal) {
  const Setpoint s0 = task_setpoint(Task::p2p, 0.0);
  EXPECT_EQ(s0.position, Eigen::Vector3d::Zero());
  EXPECT_EQ(s0.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(s0.acceleration, Eigen::Vector3d::Zero());
  for (double t : {10.0, 12.0, 15.0, 40.0}) {
    const Setpoint s = task_setpoint(Task::p2p, t);
    EXPECT_EQ(s.position, Eigen::Vector3d(1, 1, -1)) << t;  // ENU (1, 1, 1)
    EXPECT_EQ(s.velocity, Eigen::Vector3d::Zero()) << t;
    EXPECT_EQ(s.acceleration, Eigen::Vector3d::Zero()) << t;
  }
}

TEST(Px4Tasks, HelixStartsAtTheOriginAtRest) {
  const Setpoint s = task_setpoint(Task::helix, 0.0);
  expect_near(s.position, Eigen::Vector3d::Zero(), 0.0, "p");
  expect_near(s.velocity, Eigen::Vector3d::Zero(), 0.0, "v");
  expect_near(s.acceleration, Eigen::Vector3d::Zero(), 0.0, "a");
  EXPECT_EQ(s.yaw, 0.0);
  EXPECT_EQ(s.yaw_rate, 0.0);
}

TEST(Px4Tasks, HelixAfterTheRampCirclesAtOneFifthOfARevolutionPerSecond) {
  // t = 7 s: theta = Omega_H T_r (0.5 + 2.5) = 2.4 pi, climbed 0.5 m per revolution = 0.6 m.
  const Setpoint s = task_setpoint(Task::helix, 7.0);
  const double th = 2.4 * pi, w = 0.4 * pi;
  expect_near(s.position, {std::sin(th), std::cos(th) - 1.0, -0.6}, 1e-14, "p");
  // North, east and down rates of the circle plus 0.1 m/s of climb.
  expect_near(s.velocity, {w * std::cos(th), -w * std::sin(th), -0.1}, 1e-14, "v");
  // Centripetal only: R w^2 towards the centre (0, -1) NED.
  expect_near(s.acceleration, {-w * w * std::sin(th), -w * w * std::cos(th), 0.0}, 1e-13, "a");
}

TEST(Px4Tasks, HelixIsContinuousAtTheEndOfItsRamp) {
  const double Tr = 2.0, eps = 1e-9;
  const Setpoint a = task_setpoint(Task::helix, Tr - eps), b = task_setpoint(Task::helix, Tr + eps);
  expect_near(a.position, b.position, 1e-8, "p");
  expect_near(a.velocity, b.velocity, 1e-8, "v");
  expect_near(a.acceleration, b.acceleration, 1e-6, "a");
  // At T_r: theta = Omega_H T_r / 2 = 0.4 pi and theta-dot = Omega_H.
  const Setpoint s = task_setpoint(Task::helix, Tr);
  expect_near(s.position, {std::sin(0.4 * pi), std::cos(0.4 * pi) - 1.0, -0.1}, 1e-14, "p(T_r)");
}

class Px4TaskDerivatives : public ::testing::TestWithParam<Task> {};

TEST_P(Px4TaskDerivatives, VelocityAndAccelerationAreTheDerivativesOfThePosition) {
  const double h = 1e-5;
  for (double t = 0.05; t < 15.0; t += 0.37) {
    const Setpoint m = task_setpoint(GetParam(), t - h), s = task_setpoint(GetParam(), t),
                   p = task_setpoint(GetParam(), t + h);
    const std::string at = "t = " + std::to_string(t);
    expect_near((p.position - m.position) / (2 * h), s.velocity, 1e-8, "dp/dt at " + at);
    expect_near((p.velocity - m.velocity) / (2 * h), s.acceleration, 1e-8, "dv/dt at " + at);
  }
}

INSTANTIATE_TEST_SUITE_P(MovingTasks, Px4TaskDerivatives, ::testing::Values(Task::p2p, Task::helix),
                         [](const auto& info) { return std::string(info.param == Task::p2p ? "p2p" : "helix"); });

}  // namespace
}  // namespace quadtune::px4
