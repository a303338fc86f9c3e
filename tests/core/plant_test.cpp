// The Newton–Euler plant (docs/model.md#2-plant) against closed-form motions and the sign
// conventions of docs/model.md#1-frames-and-kinematics, and the disturbance terms of the perturbed
// cases.
#include "core/plant.hpp"

#include <cmath>
#include <cstdlib>
#include <new>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/disturbance.hpp"
#include "core/integrators/bs3.hpp"
#include "core/integrators/rk4.hpp"
#include "core/kinematics.hpp"

// Heap allocations are counted (counting_allocator.hpp) to show the hot paths make none.
#include "counting_allocator.hpp"

namespace quadtune {
namespace {

using X12 = StateVec<12>;

X12 pack(const RigidState& s) {
  X12 x;
  x << s.r_I, s.v_I, s.eta, s.zeta_B;
  return x;
}

RigidState unpack(const X12& x) {
  RigidState s;
  s.r_I = x.segment<3>(0);
  s.v_I = x.segment<3>(3);
  s.eta = x.segment<3>(6);
  s.zeta_B = x.segment<3>(9);
  return s;
}

/// The plant as an ODE under a constant wrench and rotor speeds.
struct ConstantInputOde {
  const Plant& plant;
  Wrench u;
  Vec4 w = Vec4::Zero();
  X12 operator()(double /*t*/, const X12& x) const {
    const RigidStateDerivative d = plant.derivative(unpack(x), u, w);
    X12 dx;
    dx << d.r_dot, d.v_dot, d.eta_dot, d.zeta_dot;
    return dx;
  }
};

TEST(Plant, FreeFallFollowsParabola) {
  const QuadParams p;
  const Plant plant(p, PlantOptions{});
  const ConstantInputOde f{plant, Wrench{}};
  X12 x = pack(RigidState{});
  const double h = 0.01;
  for (int k = 0; k < 200; ++k) x = rk4_step(f, k * h, h, x);
  const double t = 2.0;
  EXPECT_NEAR(x[2], -0.5 * p.g * t * t, 1e-10);
  EXPECT_NEAR(x[5], -p.g * t, 1e-11);
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[1], 0.0);
  EXPECT_EQ(x.tail<6>().cwiseAbs().maxCoeff(), 0.0);
}

TEST(Plant, HoverThrustHoldsLevelVehicleStill) {
  const QuadParams p;
  const Plant plant(p, PlantOptions{});
  Wrench u;
  u.F = p.m * p.g;
  const ConstantInputOde f{plant, u};
  X12 x = pack(RigidState{});
  const double h = 1e-3;
  for (int k = 0; k < 10000; ++k) x = bs3_step(f, k * h, h, x);
  EXPECT_LE(x.cwiseAbs().maxCoeff(), 1e-12) << x.transpose();
}

TEST(Plant, PureRollTorqueSpinsAboutB1) {
  QuadParams p;
  p.Ixx = 1e-3;  // unequal inertias: the spin must still stay on b1
  p.Iyy = 2e-3;
  p.Izz = 3e-3;
  const Plant plant(p, PlantOptions{});
  Wrench u;
  u.tau_B = Vec3(2e-3, 0.0, 0.0);

  const RigidStateDerivative d0 = plant.derivative(RigidState{}, u, Vec4::Zero());
  EXPECT_DOUBLE_EQ(d0.zeta_dot[0], u.tau_B[0] / p.Ixx);
  EXPECT_EQ(d0.zeta_dot[1], 0.0);
  EXPECT_EQ(d0.zeta_dot[2], 0.0);

  const ConstantInputOde f{plant, u};
  X12 x = pack(RigidState{});
  const double h = 1e-3;
  for (int k = 0; k < 500; ++k) x = rk4_step(f, k * h, h, x);
  const double t = 0.5, alpha = u.tau_B[0] / p.Ixx;
  const RigidState s = unpack(x);
  EXPECT_NEAR(s.zeta_B[0], alpha * t, 1e-12);
  EXPECT_NEAR(s.eta[0], 0.5 * alpha * t * t, 1e-12);
  EXPECT_EQ(s.zeta_B[1], 0.0);
  EXPECT_EQ(s.zeta_B[2], 0.0);
  EXPECT_EQ(s.eta[1], 0.0);
  EXPECT_EQ(s.eta[2], 0.0);
}

TEST(Plant, PositivePitchAcceleratesAlongPlusX) {
  const QuadParams p;
  const Plant plant(p, PlantOptions{});
  RigidState x;
  x.eta = Vec3(0.0, 0.1, 0.0);
  Wrench u;
  u.F = p.m * p.g / std::cos(0.1);
  const RigidStateDerivative d = plant.derivative(x, u, Vec4::Zero());
  EXPECT_NEAR(d.v_dot[0], p.g * std::tan(0.1), 1e-12);
  EXPECT_GT(d.v_dot[0], 0.0);
  EXPECT_NEAR(d.v_dot[1], 0.0, 1e-15);
  EXPECT_NEAR(d.v_dot[2], 0.0, 1e-12);
}

TEST(Plant, PositiveRollAcceleratesAlongMinusY) {
  const QuadParams p;
  const Plant plant(p, PlantOptions{});
  RigidState x;
  x.eta = Vec3(0.1, 0.0, 0.0);
  Wrench u;
  u.F = p.m * p.g / std::cos(0.1);
  const RigidStateDerivative d = plant.derivative(x, u, Vec4::Zero());
  EXPECT_NEAR(d.v_dot[1], -p.g * std::tan(0.1), 1e-12);
  EXPECT_LT(d.v_dot[1], 0.0);
  EXPECT_NEAR(d.v_dot[0], 0.0, 1e-15);
  EXPECT_NEAR(d.v_dot[2], 0.0, 1e-12);
}

TEST(Plant, AeroDragOpposesVelocityRelativeToWind) {
  const QuadParams p;
  PlantOptions o;
  o.aero_drag = true;
  const Plant plant(p, o);
  RigidState x;
  x.v_I = Vec3(1.0, -2.0, 0.5);
  x.zeta_B = Vec3(0.3, -0.2, 0.1);
  Wrench u;
  u.F = p.m * p.g;
  const RigidStateDerivative d = plant.derivative(x, u, Vec4::Zero());
  EXPECT_LT(d.v_dot.dot(x.v_I), 0.0);
  EXPECT_LE((d.v_dot + p.k1e / p.m * x.v_I).cwiseAbs().maxCoeff(), 1e-14);
  // Equal inertias: zeta x I zeta = 0, so only the drag torque acts.
  const Vec3 expected_zeta_dot(-p.k2e * 0.3 / p.Ixx, p.k3e * 0.2 / p.Iyy, -p.k4e * 0.1 / p.Izz);
  EXPECT_LE((d.zeta_dot - expected_zeta_dot).cwiseAbs().maxCoeff(), 1e-12);

  o.wind_I = x.v_I;  // moving with the air: no drag force
  const RigidStateDerivative dw = Plant(p, o).derivative(x, u, Vec4::Zero());
  EXPECT_LE(dw.v_dot.cwiseAbs().maxCoeff(), 1e-14);

  const RigidStateDerivative off = Plant(p, PlantOptions{}).derivative(x, u, Vec4::Zero());
  EXPECT_LE(off.v_dot.cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LE(off.zeta_dot.cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Disturbance, GyroTorqueFollowsFormulaAndVanishesAtEqualRotorSpeeds) {
  const QuadParams p;
  const Vec3 zeta(0.4, -0.7, 1.3);
  EXPECT_EQ(gyro_torque_B(p, zeta, Vec4::Constant(150.0)), Vec3::Zero());

  const Vec4 w(100.0, 160.0, 120.0, 150.0);
  const double omega_r = -100.0 + 160.0 - 120.0 + 150.0;  // 90 rad/s
  const Vec3 expected = -p.I_r * zeta.cross(Vec3::UnitZ()) * omega_r;
  const Vec3 got = gyro_torque_B(p, zeta, w);
  EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_NEAR(got[0], -p.I_r * omega_r * zeta[1], 1e-18);
  EXPECT_NEAR(got[1], p.I_r * omega_r * zeta[0], 1e-18);
  EXPECT_EQ(got[2], 0.0);
}

TEST(Plant, GyroscopicTorqueActsOnlyWhenEnabled) {
  const QuadParams p;
  RigidState x;
  x.zeta_B = Vec3(0.4, -0.7, 1.3);
  const Vec4 w(100.0, 160.0, 120.0, 150.0);
  PlantOptions o;
  o.gyroscopic = true;
  const Vec3 with = Plant(p, o).derivative(x, Wrench{}, w).zeta_dot;
  const Vec3 without = Plant(p, PlantOptions{}).derivative(x, Wrench{}, w).zeta_dot;
  EXPECT_LE(without.cwiseAbs().maxCoeff(), 1e-15);  // equal inertias, no torque
  const Vec3 expected = gyro_torque_B(p, x.zeta_B, w).cwiseQuotient(Vec3(p.Ixx, p.Iyy, p.Izz));
  EXPECT_LE((with - without - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(expected.norm(), 1e-3);
}

TEST(Plant, DerivativeMatchesKinematicsAtRandomState) {
  QuadParams p;
  p.Ixx = 1e-3;
  p.Iyy = 2e-3;
  p.Izz = 3e-3;
  PlantOptions o;
  o.aero_drag = true;
  o.gyroscopic = true;
  o.wind_I = Vec3(0.5, -0.3, 0.1);
  const Plant plant(p, o);
  RigidState x;
  x.r_I = Vec3(1, 2, 3);
  x.v_I = Vec3(0.3, -0.4, 0.2);
  x.eta = Vec3(0.5, -0.8, 2.0);
  x.zeta_B = Vec3(1.0, -0.5, 0.7);
  Wrench u;
  u.F = 3.5;
  u.tau_B = Vec3(0.01, -0.02, 0.003);
  const Vec4 w(140, 150, 160, 170);
  const RigidStateDerivative d = plant.derivative(x, u, w);

  const Mat3 I = p.inertia();
  const Vec3 v_dot = (rotation_IB(x.eta) * Vec3::UnitZ() * u.F - p.m * p.g * Vec3::UnitZ() +
                      aero_force_I(p, x.v_I, o.wind_I)) / p.m;
  const Vec3 zeta_dot = I.inverse() * (u.tau_B - x.zeta_B.cross(I * x.zeta_B) +
                                       gyro_torque_B(p, x.zeta_B, w) + aero_torque_B(p, x.zeta_B));
  EXPECT_EQ(d.r_dot, x.v_I);
  EXPECT_LE((d.v_dot - v_dot).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LE((d.eta_dot - euler_rate_matrix_inverse(x.eta) * x.zeta_B).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LE((d.zeta_dot - zeta_dot).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(Plant, DerivativeAllocatesNothing) {
  const QuadParams p;
  PlantOptions o;
  o.aero_drag = true;
  o.gyroscopic = true;
  const Plant plant(p, o);
  RigidState x;
  x.eta = Vec3(0.1, 0.2, 0.3);
  x.zeta_B = Vec3(0.1, 0.2, 0.3);
  Wrench u;
  u.F = 3.0;
  const long before = g_allocations;
  double sink = 0.0;
  for (int k = 0; k < 100; ++k) sink += plant.derivative(x, u, Vec4::Constant(150.0)).zeta_dot[0];
  EXPECT_EQ(g_allocations - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace quadtune
