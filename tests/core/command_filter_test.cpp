// The attitude-command pipeline: tilt limit, critically damped filter, desired attitude.
#include <gtest/gtest.h>

#include <cmath>

#include "core/command_filter.hpp"

namespace quadtune {
namespace {

TEST(CommandFilter, AccelerationIsCriticallyDampedSecondOrder) {
  const Vec2 a = command_filter_acceleration(Vec2(0.3, -0.1), Vec2(0.1, 0.2), Vec2(1.0, -2.0), 50.0);
  EXPECT_DOUBLE_EQ(a[0], 2500.0 * 0.2 - 100.0 * 1.0);
  EXPECT_DOUBLE_EQ(a[1], 2500.0 * -0.3 + 100.0 * 2.0);
  EXPECT_EQ(command_filter_acceleration(Vec2(0.2, 0.4), Vec2(0.2, 0.4), Vec2::Zero(), 100.0),
            Vec2::Zero());
}

TEST(CommandFilter, StepResponseMatchesClosedFormWithoutOvershoot) {
  // x(t) = 1 - (1 + wn t) e^{-wn t} for a unit step from rest.
  const double wn = 100.0, h = 1e-5;
  Vec2 x = Vec2::Zero(), xd = Vec2::Zero();
  const Vec2 cmd(1.0, -0.5);
  double peak = 0.0;
  for (int k = 0; k < 10000; ++k) {  // RK4 to t = 0.1 s
    auto f = [&](const Vec2& p, const Vec2& v) { return command_filter_acceleration(cmd, p, v, wn); };
    const Vec2 k1x = xd, k1v = f(x, xd);
    const Vec2 k2x = xd + 0.5 * h * k1v, k2v = f(x + 0.5 * h * k1x, xd + 0.5 * h * k1v);
    const Vec2 k3x = xd + 0.5 * h * k2v, k3v = f(x + 0.5 * h * k2x, xd + 0.5 * h * k2v);
    const Vec2 k4x = xd + h * k3v, k4v = f(x + h * k3x, xd + h * k3v);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    xd += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    peak = std::max(peak, x[0]);
    const double t = (k + 1) * h;
    if (k % 1000 == 999) {
      EXPECT_NEAR(x[0], 1.0 - (1.0 + wn * t) * std::exp(-wn * t), 1e-9);
      EXPECT_NEAR(x[1], -0.5 * (1.0 - (1.0 + wn * t) * std::exp(-wn * t)), 1e-9);
    }
  }
  EXPECT_LE(peak, 1.0);
}

TEST(CommandFilter, TiltLimitSaturatesEachAngleAndFlags) {
  ControllerOptions o;
  TiltLimited t = limit_tilt(Vec2(0.5, -0.9), o);
  EXPECT_FALSE(t.active);
  EXPECT_EQ(t.att_cmd, Vec2(0.5, -0.9));
  t = limit_tilt(Vec2(0.5, -1.7), o);
  EXPECT_TRUE(t.active);
  EXPECT_EQ(t.att_cmd, Vec2(0.5, -1.0));
  t = limit_tilt(Vec2(3.0, 0.0), o);
  EXPECT_TRUE(t.active);
  EXPECT_EQ(t.att_cmd, Vec2(1.0, 0.0));
  o.tilt_limit = false;
  t = limit_tilt(Vec2(3.0, 0.0), o);
  EXPECT_FALSE(t.active);
  EXPECT_EQ(t.att_cmd, Vec2(3.0, 0.0));
}

TEST(CommandFilter, DesiredAttitudeTakesRollPitchFromFilterAndYawFromReference) {
  ControllerState s;
  s.att_d = Vec2(0.1, 0.2);
  s.att_d_dot = Vec2(0.3, 0.4);
  Reference ref;
  ref.psi = 0.5;
  ref.psi_dot = 0.6;
  ref.psi_ddot = 0.7;
  const DesiredAttitude d = desired_attitude(s, Vec2(0.8, 0.9), ref);
  EXPECT_EQ(d.eta, Vec3(0.1, 0.2, 0.5));
  EXPECT_EQ(d.eta_dot, Vec3(0.3, 0.4, 0.6));
  EXPECT_EQ(d.eta_ddot, Vec3(0.8, 0.9, 0.7));
}

}  // namespace
}  // namespace quadtune
