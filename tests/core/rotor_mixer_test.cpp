// The "+" mixer of docs/model.md#rotors-motors-disturbances and the two actuator modes.
#include "core/rotor_mixer.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

void expect_wrench_near(const Wrench& a, const Wrench& b, double tol_F, double tol_tau) {
  EXPECT_NEAR(a.F, b.F, tol_F);
  EXPECT_LE((a.tau_B - b.tau_B).cwiseAbs().maxCoeff(), tol_tau)
      << a.tau_B.transpose() << " vs " << b.tau_B.transpose();
}

TEST(RotorMixer, MixFollowsTheModelsFormulas) {
  const QuadParams p;
  const Vec4 w_sq(10000.0, 20000.0, 30000.0, 45000.0);
  const Wrench u = mix(p, w_sq);
  EXPECT_DOUBLE_EQ(u.F, p.b * 105000.0);
  EXPECT_DOUBLE_EQ(u.tau_B[0], p.b * p.L * (45000.0 - 20000.0));  // roll: rotor 4 minus 2
  EXPECT_DOUBLE_EQ(u.tau_B[1], p.b * p.L * (30000.0 - 10000.0));  // pitch: rotor 3 minus 1
  EXPECT_DOUBLE_EQ(u.tau_B[2], p.d * (20000.0 + 45000.0 - 10000.0 - 30000.0));
}

TEST(RotorMixer, MixInvertsInverseMixWhereNothingClips) {
  const QuadParams p;
  Rng rng(derive_seed(3, {1}));
  for (int n = 0; n < 200; ++n) {
    const Vec4 w_sq = Vec4(rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()) * p.w_max * p.w_max;
    const Wrench u = mix(p, w_sq);
    const Vec4 back = inverse_mix(p, u);
    EXPECT_LE((back - w_sq).cwiseAbs().maxCoeff(), 1e-9 * p.w_max * p.w_max);
    expect_wrench_near(mix(p, back), u, 1e-12, 1e-14);

    const ActuatorOutput out = actuate(p, ActuatorMode::Clipped, u);
    EXPECT_FALSE(out.out_of_range);
    expect_wrench_near(out.applied, u, 1e-12, 1e-14);
  }
}

TEST(RotorMixer, HoverCommandGivesEqualRotorSpeeds) {
  const QuadParams p;
  Wrench u;
  u.F = p.m * p.g;
  const ActuatorOutput out = actuate(p, ActuatorMode::Ideal, u);
  EXPECT_FALSE(out.out_of_range);
  const double w_sq = p.m * p.g / (4.0 * p.b);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(out.w_sq[k], w_sq, 1e-9);
    EXPECT_NEAR(out.w[k], std::sqrt(w_sq), 1e-12);
  }
}

// Large roll torque at low thrust: rotor 2 would need w^2 < 0.
Wrench needs_negative_speed(const QuadParams& p) {
  Wrench u;
  u.F = 0.5 * p.m * p.g;
  u.tau_B = Vec3(0.2, 0.0, 0.0);
  return u;
}

// Four times the thrust the rotors can make.
Wrench needs_excess_speed(const QuadParams& p) {
  Wrench u;
  u.F = 16.0 * p.b * p.w_max * p.w_max;
  return u;
}

TEST(RotorMixer, ImpossibleCommandIsFlaggedInBothModes) {
  const QuadParams p;
  const double w_sq_max = p.w_max * p.w_max;
  ASSERT_LT(inverse_mix(p, needs_negative_speed(p))[1], 0.0);
  ASSERT_GT(inverse_mix(p, needs_excess_speed(p)).minCoeff(), w_sq_max);
  for (const Wrench& u : {needs_negative_speed(p), needs_excess_speed(p)}) {
    for (ActuatorMode mode : {ActuatorMode::Ideal, ActuatorMode::Clipped}) {
      const ActuatorOutput out = actuate(p, mode, u);
      EXPECT_TRUE(out.out_of_range);
      EXPECT_GE(out.w_sq.minCoeff(), 0.0);
      EXPECT_LE(out.w_sq.maxCoeff(), w_sq_max);
      for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(out.w[k], std::sqrt(out.w_sq[k]));
    }
  }
  const ActuatorOutput neg = actuate(p, ActuatorMode::Ideal, needs_negative_speed(p));
  EXPECT_EQ(neg.w_sq[1], 0.0);
  const ActuatorOutput big = actuate(p, ActuatorMode::Ideal, needs_excess_speed(p));
  EXPECT_EQ(big.w_sq, Vec4::Constant(w_sq_max));
}

TEST(RotorMixer, ClippedModeAppliesWhatClippedRotorsProduce) {
  const QuadParams p;
  for (const Wrench& u : {needs_negative_speed(p), needs_excess_speed(p)}) {
    const ActuatorOutput out = actuate(p, ActuatorMode::Clipped, u);
    const Wrench expected = mix(p, out.w_sq);
    EXPECT_EQ(out.applied.F, expected.F);
    EXPECT_EQ(out.applied.tau_B, expected.tau_B);
    EXPECT_GT(std::abs(out.applied.F - u.F) + (out.applied.tau_B - u.tau_B).norm(), 1e-3);
  }
}

TEST(RotorMixer, IdealModeAppliesCommandAsIs) {
  const QuadParams p;
  for (const Wrench& u : {needs_negative_speed(p), needs_excess_speed(p)}) {
    const ActuatorOutput out = actuate(p, ActuatorMode::Ideal, u);
    EXPECT_EQ(out.applied.F, u.F);
    EXPECT_EQ(out.applied.tau_B, u.tau_B);
  }
}

TEST(RotorMixer, NonFiniteCommandIsOutOfRange) {
  const QuadParams p;
  Wrench u;
  u.F = std::nan("");
  const ActuatorOutput out = actuate(p, ActuatorMode::Ideal, u);
  EXPECT_TRUE(out.out_of_range);
  EXPECT_EQ(out.w_sq, Vec4::Zero());
}

}  // namespace
}  // namespace quadtune
