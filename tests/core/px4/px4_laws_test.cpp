// Each PX4 law of the cascade against values worked out from the specification's formulas
// (docs/px4.md; the specification's sections 3-7). The expected values are computed here, in
// float32 where the law runs in float32 (section 0) and in the order the specification writes,
// so most compare to a few float ulps; the decimals the specification prints are checked too.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/px4/attitude_control.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/control_allocation.hpp"
#include "core/px4/gyro_filter.hpp"
#include "core/px4/parameters.hpp"
#include "core/px4/position_control.hpp"
#include "core/px4/px4_run.hpp"
#include "core/px4/rate_control.hpp"

namespace quadtune::px4 {
namespace {

CascadeSettings x500_settings() { return cascade_settings(x500_params()); }

// ---------------------------------------------------------------- section 3: gyro filtering

TEST(Px4GyroFilter, ButterworthCoefficientsAt400And40HzAreTheSpecifications) {
  const Butterworth2 lpf(400.f, 40.f);
  // ohm = tan(pi fc/fs), c = 1 + 2 cos(pi/4) ohm + ohm^2, b0 = ohm^2/c, a1 = 2(ohm^2-1)/c,
  // a2 = (1 - 2 cos(pi/4) ohm + ohm^2)/c, in double: the float coefficients round these.
  const double ohm = std::tan(M_PI * 40.0 / 400.0);
  const double c = 1.0 + 2.0 * std::cos(M_PI / 4.0) * ohm + ohm * ohm;
  EXPECT_NEAR(lpf.b0(), ohm * ohm / c, 2e-8);
  EXPECT_NEAR(lpf.a1(), 2.0 * (ohm * ohm - 1.0) / c, 2e-7);
  EXPECT_NEAR(lpf.a2(), (1.0 - 2.0 * std::cos(M_PI / 4.0) * ohm + ohm * ohm) / c, 1e-7);
  // The decimals of section 3.
  EXPECT_NEAR(lpf.b0(), 0.06745527, 2e-8);
  EXPECT_NEAR(lpf.a1(), -1.14298050, 2e-7);
  EXPECT_NEAR(lpf.a2(), 0.41280160, 1e-7);
}

TEST(Px4GyroFilter, ButterworthStepResponseIsDirectFormTwoFromRest) {
  Butterworth2 lpf(400.f, 40.f);
  const float b0 = lpf.b0(), a1 = lpf.a1(), a2 = lpf.a2();
  // d0 = x - a1 d1 - a2 d2, y = b0 d0 + b1 d1 + b2 d2 (b1 = 2 b0, b2 = b0), state from 0.
  const float d0_1 = 1.f;  // first sample: d1 = d2 = 0
  EXPECT_FLOAT_EQ(lpf.apply(1.f), b0 * d0_1);
  const float d0_2 = 1.f - a1 * d0_1;
  EXPECT_FLOAT_EQ(lpf.apply(1.f), b0 * d0_2 + 2.f * b0 * d0_1);
  const float d0_3 = 1.f - a1 * d0_2 - a2 * d0_1;
  EXPECT_FLOAT_EQ(lpf.apply(1.f), b0 * d0_3 + 2.f * b0 * d0_2 + b0 * d0_1);
  // Unity DC gain: the response settles at the input.
  float y = 0.f;
  for (int i = 0; i < 400; ++i) y = lpf.apply(1.f);
  EXPECT_NEAR(y, 1.f, 1e-6f);
}

TEST(Px4GyroFilter, ButterworthOutsideZeroToNyquistIsAPassThrough) {
  for (float cutoff : {0.f, -5.f, 200.f, 300.f}) {
    Butterworth2 lpf(400.f, cutoff);
    EXPECT_EQ(lpf.apply(0.7f), 0.7f) << cutoff;
    EXPECT_EQ(lpf.apply(-2.f), -2.f) << cutoff;
  }
}

TEST(Px4GyroFilter, AlphaFilterConstantsAreTheSpecifications) {
  // alpha = dt / (tau + dt), tau = 1 / (2 pi fc) with 2 pi the float 6.28318531.
  auto alpha = [](float dt, float fc) {
    const float tau = 1.f / (6.28318531f * fc);
    return dt / (tau + dt);
  };
  EXPECT_FLOAT_EQ(AlphaFilter::alpha_for(1.f / 400.f, 30.f), alpha(1.f / 400.f, 30.f));
  EXPECT_NEAR(AlphaFilter::alpha_for(1.f / 400.f, 30.f), 0.3203007, 1e-7);   // D term, IMU_DGYRO_CUTOFF
  EXPECT_NEAR(AlphaFilter::alpha_for(1.f / 400.f, 2.f), 0.03045903, 1e-8);   // yaw torque, MC_YAW_TQ_CUTOFF
  EXPECT_NEAR(AlphaFilter::alpha_for(0.01f, 5.f), 0.2390572, 1e-7);          // velocity derivative, MPC_VELD_LP
  // No filtering for a cutoff that is not in (0, fs/2).
  EXPECT_EQ(AlphaFilter::alpha_for(1.f / 400.f, 0.f), 1.f);
  EXPECT_EQ(AlphaFilter::alpha_for(1.f / 400.f, 200.f), 1.f);
  AlphaFilter f(0.25f);
  EXPECT_FLOAT_EQ(f.update(4.f), 1.f);                 // s = 0 + 0.25 (4 - 0)
  EXPECT_FLOAT_EQ(f.update(4.f), 1.f + 0.25f * 3.f);   // s = 1 + 0.25 (4 - 1)
}

TEST(Px4GyroFilter, AngularAccelerationIsTheLowPassedDifferenceOfFilteredRates) {
  const float fg = 400.f;
  GyroAxisFilter axis(fg, 40.f, 30.f, 1.f / clampf(1.f / fg, 2e-5f, 0.02f));
  Butterworth2 rate(fg, 40.f);
  const float alpha = AlphaFilter::alpha_for(1.f / fg, 30.f);
  // w_dot = (y - y_prev) / dt_g, then s <- s + alpha (w_dot - s); y_prev and s start at 0.
  float y_prev = 0.f, s = 0.f;
  for (float raw : {0.5f, 0.5f, -0.2f, 1.f}) {
    axis.sample(raw);
    const float y = rate.apply(raw);
    s = s + alpha * ((y - y_prev) * 400.f - s);
    y_prev = y;
    EXPECT_FLOAT_EQ(axis.rate(), y);
    EXPECT_FLOAT_EQ(axis.acceleration(), s);
  }
}

// ---------------------------------------------------------------- section 4: rate PID

// Gains with K = 1 and the yaw low-pass off (cutoff 0), so that one tick's torque is the PID alone.
RateGains plain_rate_gains() {
  RateGains g;
  g.p = {0.15f, 0.15f, 0.2f};
  g.i = {0.2f, 0.2f, 0.1f};
  g.d = {0.003f, 0.003f, 0.f};
  g.ff = {0.05f, 0.f, 0.f};
  g.integrator_limit = {0.3f, 0.3f, 0.3f};
  g.yaw_torque_cutoff_hz = 0.f;
  return g;
}

// i_f = max(0, 1 - (e / 6.981317)^2) (6.981317 rad/s = 400 deg/s).
float fade(float e) {
  const float r = e / (400.f * (kPi / 180.f));
  return std::fmax(0.f, 1.f - r * r);
}

TEST(Px4RateControl, OneTickIsPErrorPlusIntegratorMinusDAccelerationPlusFeedForward) {
  const RateGains g = plain_rate_gains();
  RateController rc(g, 0.0025f);
  const V3 sp{1.f, -0.5f, 0.3f}, w{0.2f, 0.1f, -0.1f}, w_dot{2.f, -1.f, 0.5f};
  const float dt = 0.0025f;
  const V3 tau1 = rc.update(sp, w, w_dot, dt);
  // tau = K_P e + I - K_D w_dot + FF sp, with I = 0 before the first update.
  for (int a = 0; a < 3; ++a) {
    const float e = sp[a] - w[a];
    EXPECT_FLOAT_EQ(tau1[a], g.p[a] * e + 0.f - g.d[a] * w_dot[a] + g.ff[a] * sp[a]) << a;
  }
  EXPECT_NEAR(tau1.x, 0.15 * 0.8 - 0.003 * 2 + 0.05 * 1, 1e-7);  // 0.164
  EXPECT_NEAR(tau1.y, 0.15 * -0.6 + 0.003 * 1, 1e-7);            // -0.087
  EXPECT_NEAR(tau1.z, 0.2 * 0.4, 1e-7);                          // 0.08
  // I = I + i_f K_I e dt, then the next tick's torque carries it.
  V3 I;
  for (int a = 0; a < 3; ++a) {
    const float e = sp[a] - w[a];
    I[a] = 0.f + fade(e) * g.i[a] * e * dt;
    EXPECT_FLOAT_EQ(rc.integral()[a], I[a]) << a;
  }
  const V3 tau2 = rc.update(sp, w, w_dot, dt);
  for (int a = 0; a < 3; ++a) {
    const float e = sp[a] - w[a];
    EXPECT_FLOAT_EQ(tau2[a], g.p[a] * e + I[a] - g.d[a] * w_dot[a] + g.ff[a] * sp[a]) << a;
  }
}

TEST(Px4RateControl, IntegratorFadesOutTowardsFourHundredDegreesPerSecond) {
  RateController rc(plain_rate_gains(), 0.0025f);
  // 200 deg/s: i_f = 1 - 0.5^2 = 0.75; 400 deg/s and beyond: i_f = 0.
  const float e200 = 200.f * (kPi / 180.f);
  rc.update({e200, 8.f, -8.f}, {}, {}, 0.0025f);
  EXPECT_FLOAT_EQ(rc.integral().x, 0.75f * 0.2f * e200 * 0.0025f);
  EXPECT_EQ(rc.integral().y, 0.f);
  EXPECT_EQ(rc.integral().z, 0.f);
}

TEST(Px4RateControl, IntegratorIsClampedAtItsLimit) {
  RateGains g = plain_rate_gains();
  g.i = {100.f, 100.f, 100.f};
  RateController rc(g, 0.0025f);
  for (int k = 0; k < 20; ++k) rc.update({3.f, -3.f, 0.f}, {}, {}, 0.0025f);
  EXPECT_EQ(rc.integral().x, 0.3f);   // MC_RR_INT_LIM
  EXPECT_EQ(rc.integral().y, -0.3f);  // MC_PR_INT_LIM, the other sign
  EXPECT_EQ(rc.integral().z, 0.f);
}

TEST(Px4RateControl, SaturationStopsWindingInTheSaturatedDirectionOnly) {
  RateController rc(plain_rate_gains(), 0.0025f);
  const float dt = 0.0025f;
  const float step = fade(0.5f) * 0.2f * 0.5f * dt;  // one tick's wind-up at |e| = 0.5 (roll, pitch)
  // Roll's torque was short upwards (sat+), pitch's downwards (sat-); yaw's below float epsilon: no flag.
  rc.set_saturation(false, {0.1f, -0.1f, 1e-7f});
  const V3 tau = rc.update({0.5f, 0.5f, 0.5f}, {}, {}, dt);
  EXPECT_EQ(rc.integral().x, 0.f);               // e <- min(e, 0)
  EXPECT_FLOAT_EQ(rc.integral().y, step);        // winds down-saturated axis upwards
  EXPECT_FLOAT_EQ(rc.integral().z, fade(0.5f) * 0.1f * 0.5f * dt);
  EXPECT_FLOAT_EQ(tau.x, 0.15f * 0.5f + 0.05f * 0.5f);  // the flags touch the integrator, not P
  rc.update({-0.5f, -0.5f, 0.f}, {}, {}, dt);
  EXPECT_FLOAT_EQ(rc.integral().x, -step);       // roll may unwind
  EXPECT_FLOAT_EQ(rc.integral().y, step);        // e <- max(e, 0)
  // Achieved torque clears every flag.
  rc.set_saturation(true, {0.1f, -0.1f, 0.f});
  rc.update({0.5f, -0.5f, 0.f}, {}, {}, dt);
  EXPECT_FLOAT_EQ(rc.integral().x, -step + step);
  EXPECT_FLOAT_EQ(rc.integral().y, step - step);
}

TEST(Px4RateControl, YawTorqueIsLowPassedAtTwoHertz) {
  RateGains g = plain_rate_gains();
  g.yaw_torque_cutoff_hz = 2.f;
  RateController rc(g, 0.0025f);
  const float alpha = AlphaFilter::alpha_for(0.0025f, 2.f);
  ASSERT_NEAR(alpha, 0.03045903, 1e-8);
  // tau_z <- s + alpha (tau_z - s), s from 0; roll and pitch unfiltered.
  const V3 t1 = rc.update({0.f, 0.f, 1.f}, {}, {}, 0.0025f);
  const float raw1 = 0.2f * 1.f;
  EXPECT_FLOAT_EQ(t1.z, 0.f + alpha * (raw1 - 0.f));
  const float I = fade(1.f) * 0.1f * 1.f * 0.0025f;
  const V3 t2 = rc.update({0.f, 0.f, 1.f}, {}, {}, 0.0025f);
  EXPECT_FLOAT_EQ(t2.z, t1.z + alpha * ((raw1 + I) - t1.z));
}

TEST(Px4RateControl, NonFiniteTorqueBecomesZeroAndTheIntegratorStillUpdates) {
  RateController rc(plain_rate_gains(), 0.0025f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const V3 tau = rc.update({0.5f, 0.f, 0.f}, {}, {nan, 0.f, 0.f}, 0.0025f);
  EXPECT_EQ(tau.x, 0.f);  // - K_D NaN
  EXPECT_FLOAT_EQ(rc.integral().x, fade(0.5f) * 0.2f * 0.5f * 0.0025f);
}

// ---------------------------------------------------------------- section 5.4: tilt limiter

// b = normalize(-a_x, -a_y, g) in float (section 5.4 with MPC_ACC_DECOUPLE = 1, f_z = -g), and
// d = b . e_z: PX4's normalisation multiplies by the reciprocal of the norm.
struct Unit {
  V3 b;
  float d;
};
Unit body_for(float ax, float ay) {
  const float n = std::sqrt(0.f + ax * ax + ay * ay + kOneG * kOneG);
  const float s = 1.f / n;
  const V3 b{-ax * s, -ay * s, kOneG * s};
  return {b, b.z};
}

TEST(Px4TiltLimit, SmallAccelerationsGiveZeroTiltThenFloatAcosSteps) {
  const float tilt_max = radians(45.f);
  const float step = std::acos(1.f - std::ldexp(1.f, -24));  // the smallest nonzero tilt
  EXPECT_NEAR(step, 3.4527e-4, 1e-8);                         // about 0.0198 deg
  int zero_up_to = -1, steps_seen = 0;
  float last = 0.f;
  for (int i = 0; i <= 2000; ++i) {
    const float a = static_cast<float>(i) * 1e-5f;  // 0 .. 0.02 m/s^2 north
    const Unit u = body_for(a, 0.f);
    const V3 out = limit_tilt(u.b, tilt_max);
    const float tilt = std::acos(out.z);
    // d is 1 or 1 - k 2^-24: the tilt is acos of that, never the continuous atan(a / g).
    const double k = (1.0 - static_cast<double>(u.d)) / std::ldexp(1.0, -24);
    ASSERT_EQ(k, std::round(k)) << a;
    if (u.d == 1.f) {
      EXPECT_EQ(out.x, 0.f) << a;
      EXPECT_EQ(out.z, 1.f) << a;
      if (zero_up_to == i - 1) zero_up_to = i;
    } else {
      // b <- cos(theta) e_z + sin(theta) r/|r| with r = (b_x, 0, 0), theta = acos(d).
      const float theta = std::acos(u.d);
      EXPECT_FLOAT_EQ(out.x, -std::sin(theta)) << a;
      EXPECT_FLOAT_EQ(out.z, std::cos(theta)) << a;
    }
    if (tilt != last) ++steps_seen;
    last = tilt;
  }
  // Exactly 0 below 2.4e-3 m/s^2 (section 0) -- in PX4's float order it holds to 3.38e-3 --
  // and the first step is the smallest float acos.
  EXPECT_GE(zero_up_to * 1e-5, 2.4e-3);
  EXPECT_LT(zero_up_to * 1e-5, 3.4e-3);
  const Unit first = body_for(static_cast<float>(zero_up_to + 1) * 1e-5f, 0.f);
  EXPECT_FLOAT_EQ(std::acos(limit_tilt(first.b, tilt_max).z), step);
  // A staircase of a few dozen values up to 0.02 m/s^2, where atan would give 2000.
  EXPECT_GT(steps_seen, 10);
  EXPECT_LT(steps_seen, 40);
}

TEST(Px4TiltLimit, ALargeAccelerationIsClampedToTiltMax) {
  const float tilt_max = radians(45.f);  // MPC_TILTMAX_AIR
  const Unit u = body_for(20.f, 0.f);     // atan(20 / g) = 64 deg
  const V3 out = limit_tilt(u.b, tilt_max);
  EXPECT_FLOAT_EQ(out.x, -std::sin(tilt_max));
  EXPECT_FLOAT_EQ(out.y, 0.f);
  EXPECT_FLOAT_EQ(out.z, std::cos(tilt_max));
  // Below the limit the direction is kept: atan(5 / g) = 27 deg, toward -y.
  const Unit v = body_for(0.f, 5.f);
  const V3 kept = limit_tilt(v.b, tilt_max);
  EXPECT_NEAR(std::acos(kept.z), std::atan(5.0 / 9.80665), 1e-6);
  EXPECT_FLOAT_EQ(kept.x, 0.f);
  EXPECT_LT(kept.y, 0.f);
}

TEST(Px4TiltLimit, BelowRootEpsilonTheTiltDirectionBecomesPlusX) {
  // 3.384e-3 m/s^2 toward +y: d = 1 - 2^-24 (one acos step) but |r|^2 = b_y^2 < 1.19e-7, so r_x = 1
  // and the vehicle tilts about 0.02 deg toward +x instead of -y (section 5.4's corner case).
  const Unit u = body_for(0.f, 3.384e-3f);
  ASSERT_EQ(u.d, 1.f - std::ldexp(1.f, -24));
  ASSERT_LT(u.b.y * u.b.y, kFltEpsilon);
  const V3 out = limit_tilt(u.b, radians(45.f));
  const float theta = std::acos(u.d);
  const float r_norm = std::sqrt(1.f + u.b.y * u.b.y);
  EXPECT_FLOAT_EQ(out.x, std::sin(theta) * (1.f / r_norm));
  EXPECT_NEAR(out.y, std::sin(theta) * u.b.y, 1e-12);  // ~ -1.2e-7: nearly nothing toward -y
  EXPECT_GT(out.x, 1000.f * std::fabs(out.y));
}

TEST(Px4TiltLimit, PositionControllerHoldsZeroTiltForAMillimetre) {
  // K_pos = K_vP = 1, nothing else: a_sp,x = (p_sp - p)_x. 3 mm gives 3e-3 m/s^2: q_d stays level
  // and the collective is the hover thrust; 1 cm gives one acos step of tilt.
  PositionGains g;
  g.pos_p = {1.f, 1.f, 1.f};
  g.vel_p = {1.f, 1.f, 1.f};
  g.hover_thrust = 0.6f;
  for (float dx : {3e-3f, 1e-2f}) {
    PositionController pc(g);
    SetpointF sp;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    sp.position = {dx, 0.f, -2.f};
    sp.velocity = sp.acceleration = {nan, nan, nan};
    AttitudeSetpoint out;
    ASSERT_TRUE(pc.update({0.f, 0.f, -2.f}, {}, sp, 0.01f, out));
    const Unit u = body_for(dx, 0.f);
    const float theta = std::acos(u.d);
    // R_22 = 1 - 2 (q_x^2 + q_y^2) = cos(theta); nose down (q_y < 0) for a setpoint ahead.
    EXPECT_NEAR(std::fabs(out.q_d.y), std::sin(theta / 2.f), 1e-9) << dx;
    EXPECT_EQ(out.q_d.x, 0.f) << dx;
    if (dx < 3.3e-3f) {
      EXPECT_EQ(out.q_d.y, 0.f);
      EXPECT_EQ(out.q_d.w, 1.f);
      EXPECT_FLOAT_EQ(out.thrust, 0.6f);  // c = T_z,ned / (b . e_z) = -H / 1
    } else {
      EXPECT_LT(out.q_d.y, 0.f);
      EXPECT_GT(theta, 1e-3f);
    }
  }
}

// ---------------------------------------------------------------- section 5: position cascade

SetpointF position_only(V3 p) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  SetpointF sp;
  sp.position = p;
  sp.velocity = sp.acceleration = {nan, nan, nan};
  return sp;
}

PositionGains x500_position_gains() {
  PositionGains g;
  g.pos_p = {0.95f, 0.95f, 1.f};      // MPC_XY_P, MPC_Z_P
  g.vel_p = {1.8f, 1.8f, 4.f};        // MPC_*_VEL_P_ACC
  g.vel_i = {0.4f, 0.4f, 2.f};        // MPC_*_VEL_I_ACC
  g.vel_d = {0.2f, 0.2f, 0.f};        // MPC_*_VEL_D_ACC
  g.veld_lp_alpha = AlphaFilter::alpha_for(0.01f, 5.f);  // MPC_VELD_LP at 100 Hz
  g.hover_thrust = 0.6f;
  return g;
}

TEST(Px4PositionControl, OneTickFromPositionErrorToThrustAndAttitude) {
  PositionController pc(x500_position_gains());
  AttitudeSetpoint out;
  // p = (0, 0, -2), v = (0.1, 0, 0.05), p_sp = (0.5, 0, -2), dt = 0.01 s.
  ASSERT_TRUE(pc.update({0.f, 0.f, -2.f}, {0.1f, 0.f, 0.05f}, position_only({0.5f, 0.f, -2.f}), 0.01f, out));
  const double g = 9.80665, H = 0.6, alpha = 0.2390572;
  // v_sp = K_pos (p_sp - p) = (0.475, 0, 0); e_v = v_sp - v = (0.375, 0, -0.05);
  // a_meas = alpha (v - 0) / dt (the derivative filter from rest) = (2.390572, 0, 1.195286);
  // a_sp = K_vP e_v - K_vD a_meas = (0.675 - 0.4781144, 0, -0.2).
  const double ax = 1.8 * 0.375 - 0.2 * alpha * 10.0, az = 4.0 * -0.05;
  // b = normalize(-a_x, 0, g) (MPC_ACC_DECOUPLE: f_z = -g), within the tilt limit;
  // T_z,ned = a_z H/g - H and c = T_z,ned / b_z, so |T_sp| = -c.
  const double bz = g / std::hypot(ax, g);
  const double c = (az * H / g - H) / bz;
  EXPECT_NEAR(out.thrust, -c, 2e-6);  // 0.6123591
  // The thrust axis tilts by atan(a_x / g) = 0.02007 rad, nose down toward the setpoint.
  const double tilt = std::acos(1.0 - 2.0 * (out.q_d.x * out.q_d.x + out.q_d.y * out.q_d.y));
  EXPECT_NEAR(tilt, std::atan2(ax, g), 2e-5);
  EXPECT_LT(out.q_d.y, 0.f);
  // Nothing saturates, so I_v = e_v K_vI dt = (0.0015, 0, -0.001).
  EXPECT_NEAR(pc.integral().x, 0.375 * 0.4 * 0.01, 1e-8);
  EXPECT_EQ(pc.integral().y, 0.f);
  EXPECT_NEAR(pc.integral().z, -0.05 * 2.0 * 0.01, 1e-8);
}

TEST(Px4PositionControl, ThrustPriorityKeepsTheVerticalAndTheHorizontalMargin) {
  // Feed-forward acceleration alone (the vehicle sits at its setpoint): a_sp = (8, 0, a_z).
  // b = normalize(-8, 0, g) tilts 39.2 deg (< 45). T_z,ned = a_z H/g - H, c = T_z,ned / b_z.
  const double g = 9.80665, H = 0.6;
  const double bx = -8.0 / std::hypot(8.0, g), bz = g / std::hypot(8.0, g);
  for (float az : {-5.f, -8.f}) {
    PositionController pc(x500_position_gains());
    SetpointF sp = position_only({0.f, 0.f, -2.f});
    sp.acceleration = {8.f, 0.f, az};
    AttitudeSetpoint out;
    // Sinking at 0.1 m/s: e_v,z = -0.1, so a_sp,z = a_z - 0.4.
    ASSERT_TRUE(pc.update({0.f, 0.f, -2.f}, {0.f, 0.f, 0.1f}, sp, 0.01f, out));
    const double a_z = az - 4.0 * 0.1;
    const double c = (a_z * H / g - H) / bz;
    double tz = c * bz, txy = c * bx;
    // m_xy = min(|T_xy|, 0.3); T_z >= -sqrt(1 - m_xy^2); T_xy <= sqrt(1 - T_z^2).
    const double m_xy = std::fmin(std::fabs(txy), 0.3);
    tz = std::fmax(tz, -std::sqrt(1.0 - m_xy * m_xy));
    const double xy_max = std::sqrt(1.0 - tz * tz);
    txy = std::fmin(std::fabs(txy), xy_max);
    EXPECT_NEAR(out.thrust, std::hypot(tz, txy), 2e-6) << az;
    EXPECT_NEAR(out.thrust, 1.0, 2e-6) << az;  // both at MPC_THR_MAX
    const double tilt = std::acos(1.0 - 2.0 * (out.q_d.x * out.q_d.x + out.q_d.y * out.q_d.y));
    EXPECT_NEAR(tilt, std::atan2(txy, -tz), 2e-5) << az;
    if (az == -8.f) {
      EXPECT_NEAR(txy, 0.3, 1e-12);  // the vertical took all but the margin
    }
    // Horizontal tracking anti-windup: a_prod = T_xy g / H < 8, so
    // e_v,x <- 0 - (2 / K_vP,x)(8 - a_prod); vertical: T_sp,z <= -1 with e_v,z <= 0 stops I_v,z.
    const double a_prod = txy * g / H;
    EXPECT_NEAR(pc.integral().x, -(2.0 / 1.8) * (8.0 - a_prod) * 0.4 * 0.01, 2e-6) << az;
    if (az == -8.f) {
      EXPECT_EQ(pc.integral().z, 0.f);
    } else {
      EXPECT_NEAR(pc.integral().z, -0.1 * 2.0 * 0.01, 1e-8);
    }
  }
}

// ---------------------------------------------------------------- section 6: yaw weight

AttitudeGains x500_attitude_gains(float yaw_weight) {
  AttitudeGains g;
  g.p = {6.5f, 6.5f, 2.8f};  // MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  g.yaw_weight = yaw_weight;
  g.rate_max = {radians(220.f), radians(220.f), radians(200.f)};
  return g;
}

TEST(Px4AttitudeControl, PureYawErrorKeepsItsSpeedWhateverTheYawWeight) {
  // Level, setpoint yawed by psi: q_r = identity, q_y = q_d = (cos psi/2, 0, 0, sin psi/2), and
  // q_d' = (cos(w acos q_y,w), 0, 0, sin(w asin q_y,z)): the yaw rate is (K_yaw / w) 2 sin(w psi / 2).
  for (float psi : {0.1f, 1.f}) {
    for (float w : {1.f, 0.4f}) {
      AttitudeController ac(x500_attitude_gains(w));
      const Q4 q_d{std::cos(psi / 2.f), 0.f, 0.f, std::sin(psi / 2.f)};
      ac.set_setpoint(q_d, 0.f);
      const V3 rate = ac.update(Q4{});
      const float qy_w = q_d.w, qy_z = q_d.z;
      const float hand = (2.8f / w) * 2.f * std::sin(w * std::asin(qy_z));
      EXPECT_NEAR(rate.z, hand, 2e-6f) << psi << " " << w;
      EXPECT_NEAR(std::cos(w * std::acos(qy_w)), std::cos(w * psi / 2.f), 1e-6f);
      EXPECT_NEAR(rate.x, 0.f, 1e-7f);
      EXPECT_NEAR(rate.y, 0.f, 1e-7f);
    }
  }
  // Small errors: the same rate at both weights (0.2799 rad/s for 0.1 rad), since K/w w psi = K psi.
  AttitudeController one(x500_attitude_gains(1.f)), weighted(x500_attitude_gains(0.4f));
  const Q4 q_d{std::cos(0.05f), 0.f, 0.f, std::sin(0.05f)};
  one.set_setpoint(q_d, 0.f);
  weighted.set_setpoint(q_d, 0.f);
  EXPECT_NEAR(one.update(Q4{}).z, 2.8 * 2 * std::sin(0.05), 1e-6);          // 0.27988
  EXPECT_NEAR(weighted.update(Q4{}).z, 7.0 * 2 * std::sin(0.02), 1e-6);     // 0.27998
}

TEST(Px4AttitudeControl, PureTiltErrorHasNoYawPart) {
  // Roll setpoint of 0.2 rad from level: the shortest rotation of the thrust axis is the whole
  // error, q_y is the identity, and only roll is commanded: 2 sin(0.1) K_roll.
  for (float w : {1.f, 0.4f}) {
    AttitudeController ac(x500_attitude_gains(w));
    ac.set_setpoint(Q4{std::cos(0.1f), std::sin(0.1f), 0.f, 0.f}, 0.f);
    const V3 rate = ac.update(Q4{});
    EXPECT_NEAR(rate.x, 6.5 * 2 * std::sin(0.1), 2e-6) << w;  // 1.29783
    EXPECT_NEAR(rate.y, 0.f, 1e-7f) << w;
    EXPECT_NEAR(rate.z, 0.f, 1e-7f) << w;
  }
}

TEST(Px4AttitudeControl, ZeroYawWeightDropsYawAndLeavesTheGain) {
  AttitudeController ac(x500_attitude_gains(0.f));  // w <= 1e-4: K_yaw not divided, yaw not corrected
  ac.set_setpoint(Q4{std::cos(0.5f), 0.f, 0.f, std::sin(0.5f)}, 0.f);
  EXPECT_NEAR(ac.update(Q4{}).z, 0.f, 1e-7f);
}

TEST(Px4AttitudeControl, YawRateFeedForwardAndRateLimits) {
  // omega_sp += (R(q)^T e_z) psi_dot_ff: level, it is added to yaw alone.
  AttitudeController ac(x500_attitude_gains(0.4f));
  ac.set_setpoint(Q4{}, 0.3f);
  const V3 rate = ac.update(Q4{});
  EXPECT_FLOAT_EQ(rate.z, 0.3f);
  EXPECT_EQ(rate.x, 0.f);
  // A yaw error of 2 rad asks (2.8/0.4) 2 sin(0.4) = 5.45 rad/s: clamped to MC_YAWRATE_MAX 200 deg/s.
  AttitudeController fast(x500_attitude_gains(0.4f));
  fast.set_setpoint(Q4{std::cos(1.f), 0.f, 0.f, std::sin(1.f)}, 0.f);
  EXPECT_FLOAT_EQ(fast.update(Q4{}).z, radians(200.f));
  fast.set_setpoint(Q4{std::cos(1.f), 0.f, 0.f, -std::sin(1.f)}, 0.f);
  EXPECT_FLOAT_EQ(fast.update(Q4{}).z, -radians(200.f));
}

// ---------------------------------------------------------------- section 7: allocation

TEST(Px4Allocation, X500EffectivenessIsSection71s) {
  const ControlAllocator alloc(x500_settings().rotors, 2);
  // Columns (-CT py, CT px, CT KM, 0, 0, -CT) with CT = 6.5, arms 0.13 in x and 0.22 / 0.20 in y.
  const float E[6][4] = {{-1.43f, 1.30f, 1.43f, -1.30f}, {0.845f, -0.845f, 0.845f, -0.845f},
                         {0.325f, 0.325f, -0.325f, -0.325f}, {0, 0, 0, 0}, {0, 0, 0, 0},
                         {-6.5f, -6.5f, -6.5f, -6.5f}};
  for (std::size_t r = 0; r < 6; ++r)
    for (std::size_t c = 0; c < 4; ++c) EXPECT_NEAR(alloc.effectiveness()[r][c], E[r][c], 1e-6) << r << "," << c;
}

// Section 7.2's normalised mix (rows motors, columns roll, pitch, yaw, Fx, Fy, Fz) and scales.
constexpr float kMix[4][6] = {{-0.43773276f, 0.70710677f, 0.90909100f, 0, 0, -0.99999994f},
                              {0.43773273f, -0.70710677f, 1.00000000f, 0, 0, -0.99999994f},
                              {0.43773276f, 0.70710677f, -0.90909100f, 0, 0, -0.99999994f},
                              {-0.43773273f, -0.70710677f, -1.00000000f, 0, 0, -0.99999994f}};

TEST(Px4Allocation, X500NormalisedMixIsSection72sTable) {
  const ControlAllocator alloc(x500_settings().rotors, 2);
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(alloc.mix()[i][j], kMix[i][j], 1e-6) << i << "," << j;
  const double s[6] = {0.41840640, 0.41840640, 0.80586076, 1.0 / 26, 1.0 / 26, 1.0 / 26};
  for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(alloc.scale()[j], s[j], 1e-7) << j;
}

TEST(Px4Allocation, AnUnsaturatedCommandIsTheMixTimesTheControl) {
  ControlAllocator alloc(x500_settings().rotors, 2);
  const V3 torque{0.1f, -0.05f, 0.02f};
  const Actuators u = alloc.allocate(torque, {0.f, 0.f, -0.6f}, 0.0025f);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(u[i], kMix[i][0] * 0.1 + kMix[i][1] * -0.05 + kMix[i][2] * 0.02 + kMix[i][5] * -0.6, 1e-6) << i;
  const AllocationStatus st = alloc.status();
  EXPECT_TRUE(st.torque_achieved);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(st.unallocated_torque[a], 0.f, 1e-6f);
}

TEST(Px4Allocation, ALargeRollAtHighThrustGivesUpThrustFirstThenRoll) {
  ControlAllocator alloc(x500_settings().rotors, 2);
  // c = (1.5, 0, 0, 0, 0, -0.8): u = 0.8 -/+ 0.6566 = (0.1434, 1.4566, 1.4566, 0.1434).
  // Thrust first: gain(M_Fz) = 0.4566 takes motors 2, 3 to 1 and 1, 4 to -0.3132; the half step
  //   (gain -0.3132, halved) splits it: (-0.1566, 1.1566, 1.1566, -0.1566), collective 0.5.
  // Roll next: gain(M_roll) = -0.1566/0.43773 = -0.35776 gives (0, 1, 1, 0).
  const Actuators u = alloc.allocate({1.5f, 0.f, 0.f}, {0.f, 0.f, -0.8f}, 0.0025f);
  const float want[4] = {0.f, 1.f, 1.f, 0.f};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(u[i], want[i], 2e-6) << i;
    EXPECT_GE(u[i], 0.f);
    EXPECT_LE(u[i], 1.f);
  }
  // c_alloc = (E u) s: roll (1.30 + 1.43) 0.4184064 = 1.14225, so 0.35775 of roll is missing
  // (positive: sat+ for the rate controller), pitch and yaw are met.
  const AllocationStatus st = alloc.status();
  EXPECT_FALSE(st.torque_achieved);
  EXPECT_NEAR(st.unallocated_torque.x, 1.5 - (1.30 + 1.43) * 0.41840640, 2e-6);
  EXPECT_NEAR(st.unallocated_torque.y, 0.f, 1e-6f);
  EXPECT_NEAR(st.unallocated_torque.z, 0.f, 1e-6f);
  // The other sign: roll short downwards.
  alloc.allocate({-1.5f, 0.f, 0.f}, {0.f, 0.f, -0.8f}, 0.0025f);
  EXPECT_NEAR(alloc.status().unallocated_torque.x, -(1.5 - (1.30 + 1.43) * 0.41840640), 2e-6);
  // And the rate controller stops winding roll upwards on it.
  RateController rc(plain_rate_gains(), 0.0025f);
  const AllocationStatus up = [&] {
    alloc.allocate({1.5f, 0.f, 0.f}, {0.f, 0.f, -0.8f}, 0.0025f);
    return alloc.status();
  }();
  rc.set_saturation(up.torque_achieved, up.unallocated_torque);
  rc.update({1.f, 0.f, 0.f}, {}, {}, 0.0025f);
  EXPECT_EQ(rc.integral().x, 0.f);
}

TEST(Px4Allocation, ARollThatFitsAtLowerThrustCostsOnlyThrust) {
  ControlAllocator alloc(x500_settings().rotors, 2);
  // c = (0.5, 0, 0, 0, 0, -0.8): u = 0.8 -/+ 0.21887; thrust gives way by 0.01887 and roll is met.
  const Actuators u = alloc.allocate({0.5f, 0.f, 0.f}, {0.f, 0.f, -0.8f}, 0.0025f);
  const double r = 0.5 * 0.43773276;
  const double cut = 0.8 * 0.99999994 + r - 1.0;
  EXPECT_NEAR(u[0], 0.8 * 0.99999994 - r - cut, 2e-6);
  EXPECT_NEAR(u[1], 1.0, 2e-6);
  EXPECT_NEAR(u[2], 1.0, 2e-6);
  EXPECT_NEAR(u[3], 0.8 * 0.99999994 - r - cut, 2e-6);
  EXPECT_TRUE(alloc.status().torque_achieved);
}

TEST(Px4Allocation, YawMayPushTheUpperBoundByFifteenPercentThenThrustGivesWay) {
  ControlAllocator alloc(x500_settings().rotors, 2);
  // c_yaw = 0.4 at thrust 0.9: u = 0.9 + 0.4 M_yaw = (1.2636, 1.3, 0.5364, 0.5). Against 1.15:
  // gain = (1.15 - 1.3)/1 = -0.15 leaves yaw 0.25 (1.1273, 1.15, 0.6727, 0.65); then thrust
  // gives way by 0.15: (0.9773, 1, 0.5227, 0.5). Roll and pitch are untouched.
  const Actuators u = alloc.allocate({0.f, 0.f, 0.4f}, {0.f, 0.f, -0.9f}, 0.0025f);
  const double base = 0.9 * 0.99999994 - 0.15;
  const double yaw = 0.4 - 0.15;
  const double want[4] = {base + yaw * 0.909091, base + yaw, base - yaw * 0.909091, base - yaw};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(u[i], want[i], 2e-6) << i;
  const AllocationStatus st = alloc.status();
  EXPECT_FALSE(st.torque_achieved);
  EXPECT_NEAR(st.unallocated_torque.z, 0.15, 2e-6);
  EXPECT_NEAR(st.unallocated_torque.x, 0.f, 1e-6f);
  // A yaw that fits under 1.15 is kept whole, and only thrust gives way: 0.2 at 0.9.
  const Actuators v = alloc.allocate({0.f, 0.f, 0.2f}, {0.f, 0.f, -0.9f}, 0.0025f);
  EXPECT_NEAR(v[1], 1.0, 2e-6);
  EXPECT_NEAR(v[0], 0.9 * 0.99999994 - 0.1 + 0.2 * 0.909091, 2e-6);
  EXPECT_TRUE(alloc.status().torque_achieved);
}

TEST(Px4Allocation, PseudoInverseOnlyClipsAndSlewLimitsTheStep) {
  // CA_METHOD 0: u = M c clipped to [0, 1]: (0.1434, 1, 1, 0.1434).
  ControlAllocator clip(x500_settings().rotors, 0);
  const Actuators u = clip.allocate({1.5f, 0.f, 0.f}, {0.f, 0.f, -0.8f}, 0.0025f);
  EXPECT_NEAR(u[0], 0.8 * 0.99999994 - 1.5 * 0.43773276, 2e-6);
  EXPECT_EQ(u[1], 1.f);
  // CA_Ri_SLEW = 0.5 s: delta = dt (u_max - u_min) / slew = 0.0025 / 0.5 = 0.005 per allocation.
  std::array<RotorGeometry, 4> rotors = x500_settings().rotors;
  for (auto& r : rotors) r.slew = 0.5f;
  ControlAllocator slew(rotors, 2);
  slew.set_previous({0.5f, 0.5f, 0.5f, 0.5f});
  const Actuators s = slew.allocate({}, {0.f, 0.f, -0.8f}, 0.0025f);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(s[i], 0.5f + 0.0025f * 1.f / 0.5f) << i;
}

// ---------------------------------------------------------------- section 7.5: thrust curve, ESC

TEST(Px4MotorOutput, ThrustCurveInvertsFxSquaredPlusOneMinusFx) {
  // f = 0.7, u = 0.5: x = -b/(2a) + sqrt(b^2/(4a^2) + u/a) with a = 0.7, b = 0.3 solves
  // 0.7 x^2 + 0.3 x = 0.5: x = 0.6576111; the ESC maps 150 + 850 x = 708.9694 rad/s.
  const double x = -0.3 / 1.4 + std::sqrt(0.09 / 1.96 + 0.5 / 0.7);
  ASSERT_NEAR(0.7 * x * x + 0.3 * x, 0.5, 1e-12);
  EXPECT_NEAR(motor_speed_command(0.5f, 0.7f, 150.f, 1000.f), 150.0 + 850.0 * x, 1e-4);
  EXPECT_NEAR(150.0 + 850.0 * x, 708.9694, 1e-4);
  // The ends: u = 0 (at or below float epsilon x = u) is 150, u = 1 is 1000.
  EXPECT_FLOAT_EQ(motor_speed_command(0.f, 0.7f, 150.f, 1000.f), 150.f);
  EXPECT_FLOAT_EQ(motor_speed_command(1e-8f, 0.7f, 150.f, 1000.f), 150.f);
  EXPECT_FLOAT_EQ(motor_speed_command(1.f, 0.7f, 150.f, 1000.f), 1000.f);
}

TEST(Px4MotorOutput, WithoutAThrustCurveTheEscMapIsLinear) {
  // THR_MDL_FAC = 0 (and any f outside (eps, 1]): x = u, w = 150 + 850 x, as A v + B with
  // v = 2x - 1, A = 425, B = 575.
  for (float u : {0.f, 0.25f, 0.5f, 0.72874427f, 1.f}) {
    EXPECT_FLOAT_EQ(motor_speed_command(u, 0.f, 150.f, 1000.f), 425.f * (2.f * u - 1.f) + 575.f) << u;
    EXPECT_NEAR(motor_speed_command(u, 0.f, 150.f, 1000.f), 150.0 + 850.0 * u, 1e-4) << u;
    EXPECT_FLOAT_EQ(motor_speed_command(u, 1.5f, 150.f, 1000.f), motor_speed_command(u, 0.f, 150.f, 1000.f)) << u;
  }
}

TEST(Px4MotorOutput, HoverThrustIsTheTrimThroughTheThrustCurve) {
  // Omega_h = sqrt(m g / (4 k_T)) = 769.432573, x_h = (Omega_h - 150) / 850 = 0.72874427;
  // u_h = f x_h^2 + (1 - f) x_h; H = u_h / mean(-M(i, Fz)), in double, then float.
  const Airframe a;
  const double omega_h = std::sqrt(a.mass * 9.80665 / (4.0 * a.k_T));
  EXPECT_NEAR(omega_h, 769.432573, 1e-6);
  const double x_h = (omega_h - 150.0) / 850.0;
  CascadeSettings s = x500_settings();
  for (float fac : {0.f, 0.7f}) {
    s.thr_mdl_fac = fac;
    const double f = fac;
    const Trim t = trim_of(a, s);
    const double u_h = f > 0 ? f * x_h * x_h + (1 - f) * x_h : x_h;
    EXPECT_NEAR(t.rotor_speed, omega_h, 1e-9);
    EXPECT_NEAR(t.actuator, u_h, 1e-12) << f;
    EXPECT_NEAR(t.hover_thrust, u_h / 0.99999994, 1e-7) << f;
    // And the ESC chain takes u_h back to the trim speed.
    EXPECT_NEAR(motor_speed_command(static_cast<float>(u_h), s.thr_mdl_fac, 150.f, 1000.f), omega_h, 1e-3) << f;
  }
  // Section 5.6's values, to one float ulp (6e-8): with PX4's float pseudo-inverse the mean of
  // -M(i, Fz) is 0.99999994 and H one ulp above u_h; a pseudo-inverse in double gives 1.
  s.thr_mdl_fac = 0.f;
  EXPECT_NEAR(trim_of(a, s).hover_thrust, 0.72874427, 7e-8);
  s.thr_mdl_fac = 0.7f;
  EXPECT_NEAR(trim_of(a, s).hover_thrust, 0.59037101, 7e-8);
}

}  // namespace
}  // namespace quadtune::px4
