#include "core/params.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

TEST(QuadParams, DefaultsAreValid) {
  const QuadParams p;
  EXPECT_EQ(p.validate(), std::nullopt);
}

TEST(QuadParams, NegativeMassIsRejectedByName) {
  QuadParams p;
  p.m = -1.0;
  EXPECT_EQ(p.validate(), "params.m = -1: must be finite and > 0");
}

TEST(QuadParams, NonFiniteAndNegativeOptionalFieldsAreRejected) {
  QuadParams p;
  p.Izz = std::nan("");
  EXPECT_EQ(p.validate(), "params.Izz = nan: must be finite and > 0");
  p = QuadParams{};
  p.k1e = -0.5;
  EXPECT_EQ(p.validate(), "params.k1e = -0.5: must be finite and >= 0");
  p = QuadParams{};
  p.I_r = 0.0;  // zero is allowed for the optional effects
  EXPECT_EQ(p.validate(), std::nullopt);
}

TEST(QuadParams, RotorsThatCannotLiftTheVehicleAreRejected) {
  QuadParams p;
  p.w_max = 100.0;
  EXPECT_EQ(p.validate(),
            "params.w_max = 100: the four rotors at full speed give 1.252 N, less than the weight "
            "2.79499 N");
}

TEST(QuadParams, ScaledMassInertiaScalesMassAndInertiaOnly) {
  const QuadParams p;
  const QuadParams q = p.scaled_mass_inertia(1.2);
  EXPECT_DOUBLE_EQ(q.m, 1.2 * p.m);
  EXPECT_DOUBLE_EQ(q.Ixx, 1.2 * p.Ixx);
  EXPECT_DOUBLE_EQ(q.Iyy, 1.2 * p.Iyy);
  EXPECT_DOUBLE_EQ(q.Izz, 1.2 * p.Izz);
  EXPECT_EQ(q.g, p.g);
  EXPECT_EQ(q.I_r, p.I_r);
  EXPECT_EQ(q.b, p.b);
  EXPECT_EQ(q.d, p.d);
  EXPECT_EQ(q.L, p.L);
  EXPECT_EQ(q.k_m, p.k_m);
  EXPECT_EQ(q.w_max, p.w_max);
  EXPECT_EQ(q.k1e, p.k1e);
  EXPECT_EQ(q.inertia(), Mat3(Vec3(q.Ixx, q.Iyy, q.Izz).asDiagonal()));
}

}  // namespace
}  // namespace quadtune
