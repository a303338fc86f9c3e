// Motor electrical model of docs/model.md#rotors-motors-disturbances at hover, recomputed by hand
// from its formulas.
#include "core/motor.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/rotor_mixer.hpp"

namespace quadtune {
namespace {

TEST(Motor, HoverCurrentAndPowerMatchTheModelsFormulas) {
  const QuadParams p;
  // w^2 = m g / (4 b) = 0.285 * 9.807 / (4 * 3.13e-5) = 22324.2 rad^2/s^2, w = 149.41 rad/s.
  const double w_sq = 0.285 * 9.807 / (4.0 * 3.13e-5);
  const double w = std::sqrt(w_sq);
  const double i = (7.5e-7 * w_sq + 1e-9 * w) / 4.3e-3;  // (d w^2 + c_v w) / k_m
  const double Pe = 4.0 * 0.67 * i * i;                  // sum_k R_a i_k^2
  EXPECT_NEAR(i, 3.894, 5e-4);
  EXPECT_NEAR(Pe, 40.6, 0.05);

  const Vec4 currents = motor_currents(p, Vec4::Constant(w), Vec4::Constant(w_sq));
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(currents[k], i, 1e-12);
  EXPECT_NEAR(electrical_power(p, currents), Pe, 1e-10);
  EXPECT_NEAR(hover_electrical_power(p), Pe, 1e-10);

  Wrench hover;
  hover.F = p.m * p.g;
  const ActuatorOutput out = actuate(p, ActuatorMode::Ideal, hover);
  EXPECT_NEAR(electrical_power(p, motor_currents(p, out.w, out.w_sq)), Pe, 1e-9);
}

TEST(Motor, CurrentsArePerRotor) {
  const QuadParams p;
  const Vec4 w(0.0, 100.0, 200.0, 340.0);
  const Vec4 i = motor_currents(p, w, w.cwiseProduct(w));
  EXPECT_EQ(i[0], 0.0);
  for (int k = 1; k < 4; ++k) EXPECT_NEAR(i[k], (p.d * w[k] * w[k] + p.c_v * w[k]) / p.k_m, 1e-12);
  EXPECT_NEAR(electrical_power(p, i), p.R_a * i.squaredNorm(), 1e-12);
  // docs/model.md#parameters-table-1-and-assumptions: about 20 A per motor at w_max
  EXPECT_GT(i[3], 20.0);
}

TEST(Motor, HeavierVehicleNeedsMoreHoverPower) {
  const QuadParams p;
  // Pe ~ (m g)^2 while friction is negligible.
  EXPECT_NEAR(hover_electrical_power(p.scaled_mass_inertia(1.2)) / hover_electrical_power(p), 1.44, 1e-4);
}

}  // namespace
}  // namespace quadtune
