// The shared outer-loop pieces (core/controllers/outer_loop.hpp) and the one Euler-kinematics
// module (core/kinematics.hpp): each piece against the formula the controllers wrote out
// before they shared it, bit for bit where the controllers' results depend on it.
#include "core/controllers/outer_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/atan.hpp"
#include "core/kinematics.hpp"
#include "core/rng.hpp"

namespace quadtune {
namespace {

TEST(OuterLoop, PositionErrorsAreDesiredMinusMeasured) {
  Measurement y;
  y.r_I = Vec3(1.0, 2.0, 3.0);
  y.v_I = Vec3(-0.5, 0.25, 0.0);
  Reference ref;
  ref.pos = Vec3(1.5, 1.0, 3.5);
  ref.vel = Vec3(0.5, 0.5, 0.5);
  const PositionErrors e = position_errors(y, ref);
  EXPECT_EQ(e.e_r, Vec3(0.5, -1.0, 0.5));
  EXPECT_EQ(e.e_v, Vec3(1.0, 0.25, 0.5));
}

TEST(OuterLoop, ThrustFloorClampsOnlyWhenOnAndBelow) {
  ControllerContext c;
  const double f_min = c.options.thrust_floor_factor * c.nominal.m * c.nominal.g;
  EXPECT_EQ(thrust_floor_force(c), f_min);
  EXPECT_EQ(thrust_floor_acceleration(c), c.options.thrust_floor_factor * c.nominal.g);

  ControllerOutput out;
  EXPECT_EQ(apply_thrust_floor(2.0 * f_min, f_min, c.options, out), 2.0 * f_min);
  EXPECT_FALSE(out.thrust_floor_active);
  EXPECT_EQ(apply_thrust_floor(f_min, f_min, c.options, out), f_min);
  EXPECT_FALSE(out.thrust_floor_active);
  EXPECT_EQ(apply_thrust_floor(-3.0, f_min, c.options, out), f_min);
  EXPECT_TRUE(out.thrust_floor_active);

  c.options.thrust_floor = false;
  ControllerOutput off;
  EXPECT_EQ(apply_thrust_floor(-3.0, f_min, c.options, off), -3.0);
  EXPECT_FALSE(off.thrust_floor_active);
}

// With the closed loop's atan (core/atan.hpp), the same for one run and for lanes.
TEST(OuterLoop, AttitudeFromForceIsBitIdenticalToThePcAndScFormulas) {
  Rng rng(derive_seed(11, {4}));
  for (int n = 0; n < 200; ++n) {
    const Vec3 f(4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 2.0, 0.1 + 10.0 * rng.uniform());
    const SinCos psi = sin_cos(1.2 * rng.uniform() - 0.6);
    const double spd = psi.s, cpd = psi.c;
    // PC's form, with psi_d.
    const double a = spd * f.x() - cpd * f.y();
    const Vec2 pc(atan_of(a / f.z()),
                  atan_of((cpd * f.x() + spd * f.y()) / std::sqrt(a * a + f.z() * f.z())));
    // SC's form, with the measured yaw.
    const double a2 = f.x() * spd - f.y() * cpd;
    const Vec2 sc(atan_of(a2 / f.z()),
                  atan_of((f.x() * cpd + f.y() * spd) / std::sqrt(a2 * a2 + f.z() * f.z())));
    const Vec2 got = attitude_from_force(f, psi);
    EXPECT_EQ(got, pc);
    EXPECT_EQ(got, sc);
  }
}

TEST(OuterLoop, AttitudeFromForcePointsTheThrustAxisAlongTheForce) {
  Rng rng(derive_seed(11, {5}));
  for (int n = 0; n < 100; ++n) {
    const Vec3 f(4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 2.0, 0.5 + 10.0 * rng.uniform());
    const double psi = 1.2 * rng.uniform() - 0.6;
    const Vec2 att = attitude_from_force(f, sin_cos(psi));
    const Vec3 b3 = thrust_axis_I(Vec3(att[0], att[1], psi));
    EXPECT_LE((b3 - f.normalized()).norm(), 1e-14);
  }
}

TEST(OuterLoop, YawFrameIsTheWcAndMcSmallAngleCommand) {
  const SinCos psi = sin_cos(0.3);
  const double ux = 0.7, uy = -0.2, g = 9.81;
  const Vec2 wc(ux * psi.s - uy * psi.c, ux * psi.c + uy * psi.s);
  EXPECT_EQ(yaw_frame(ux, uy, psi), wc);
  const Vec2 mc((ux * psi.s - uy * psi.c) / g, (ux * psi.c + uy * psi.s) / g);
  const Vec2 got = yaw_frame(ux, uy, psi) / g;
  EXPECT_EQ(got, mc);
}

TEST(OuterLoop, FinishAppliesTheTiltLimitAndTheFilter) {
  ControllerOptions o;
  ControllerState s;
  s.att_d = Vec2(0.1, -0.2);
  s.att_d_dot = Vec2(0.5, 0.25);
  const Vec3 e_r(0.1, 0.2, 0.3);

  ControllerOutput out;
  finish_outer_loop(Vec2(0.3, -0.4), e_r, s, o, out);
  EXPECT_EQ(out.att_cmd, Vec2(0.3, -0.4));
  EXPECT_FALSE(out.tilt_limit_active);
  EXPECT_EQ(out.att_d_ddot,
            command_filter_acceleration(out.att_cmd, s.att_d, s.att_d_dot, o.filter_wn));
  EXPECT_EQ(out.xi_dot, e_r);

  ControllerOutput sat;
  finish_outer_loop(Vec2(0.3, -4.0), e_r, s, o, sat);
  EXPECT_EQ(sat.att_cmd, Vec2(0.3, -o.tilt_max));
  EXPECT_TRUE(sat.tilt_limit_active);
  EXPECT_FALSE(sat.thrust_floor_active);
}

// The hot path's written-out forms against the matrices they stand for.
TEST(EulerKinematics, WrittenOutFormsAgreeWithTheMatrices) {
  Rng rng(derive_seed(11, {6}));
  for (int n = 0; n < 100; ++n) {
    const Vec3 eta(1.6 * rng.uniform() - 0.8, 1.6 * rng.uniform() - 0.8, 2.0 * rng.uniform() - 1.0);
    const Vec3 zeta(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    const EulerTrig t(eta);
    EXPECT_EQ(t.W(), euler_rate_matrix(eta));
    EXPECT_EQ(thrust_axis_I(t), thrust_axis_I(eta));
    EXPECT_EQ(thrust_axis_I(t), Vec3(rotation_IB(eta).col(2)));
    const Vec3 rates = euler_rates(t, zeta);
    EXPECT_LE((t.W() * rates - zeta).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((euler_rate_matrix_inverse(eta) * zeta - rates).cwiseAbs().maxCoeff(), 1e-14);
  }
}

}  // namespace
}  // namespace quadtune
