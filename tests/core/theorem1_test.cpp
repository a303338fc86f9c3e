// Theorem 1's gain conditions (41)–(43) for PC.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/gain_set.hpp"
#include "core/theorem1.hpp"

namespace quadtune {
namespace {

constexpr double kMass = 0.285;

TEST(Theorem1, PaperGainsMeetAllThreeConditions) {
  const auto c = check_theorem1(PcGains::paper(), kMass);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].id, "41");
  EXPECT_EQ(c[1].id, "42");
  EXPECT_EQ(c[2].id, "43");
  for (const auto& x : c) EXPECT_TRUE(x.met) << x.id << ": " << x.lhs << " <= " << x.rhs;
  EXPECT_TRUE(theorem1_met(c));
  // By hand: (41) max{1.425 - 12.6868, (6.4503 + 0.0959) / 2, 0.285 - 0.0394} = 3.2731.
  EXPECT_DOUBLE_EQ(c[0].lhs, 5.4638);
  EXPECT_NEAR(c[0].rhs, 3.2731, 1e-12);
  // (42) 0.1425 - 2.7319 + 7.1162^2 / 10.4364 + 0.57.
  EXPECT_DOUBLE_EQ(c[1].lhs, 6.3434);
  EXPECT_NEAR(c[1].rhs, 0.1425 - 2.7319 + 7.1162 * 7.1162 / 10.4364 + 0.57, 1e-12);
  // (43) 1 / (4 * 10.8302).
  EXPECT_DOUBLE_EQ(c[2].lhs, 0.4723);
  EXPECT_NEAR(c[2].rhs, 1.0 / (4.0 * 10.8302), 1e-15);
}

TEST(Theorem1, TinySurfaceGainBreaksCondition43Only) {
  PcGains g = PcGains::paper();
  g.k[1] = 0.01;
  const auto c = check_theorem1(g, kMass);
  EXPECT_TRUE(c[0].met);
  EXPECT_TRUE(c[1].met);
  EXPECT_FALSE(c[2].met);
  EXPECT_DOUBLE_EQ(c[2].lhs, 0.01);
  EXPECT_FALSE(theorem1_met(c));
}

TEST(Theorem1, SmallKpMakesCondition42UndefinedAndNotMet) {
  PcGains g = PcGains::paper();
  g.kp = Vec3(0.1, 0.1, 0.1);
  g.ki = Vec3::Zero();  // n_den = 2 (0.1 - 0.285) < 0
  const auto c = check_theorem1(g, kMass);
  EXPECT_FALSE(c[0].met);
  EXPECT_TRUE(std::isinf(c[1].rhs));
  EXPECT_FALSE(c[1].met);
}

TEST(Theorem1, EpsilonsChangeTheBounds) {
  Theorem1Options o;
  o.epsilon3 = 100.0;  // (43): 0.4723 > 100 / 43.32 fails
  const auto c = check_theorem1(PcGains::paper(), kMass, o);
  EXPECT_NEAR(c[2].rhs, 100.0 / (4.0 * 10.8302), 1e-12);
  EXPECT_FALSE(c[2].met);
}

TEST(Theorem1, UntunedPcGainsMeetAllThreeConditions) {
  const GainSet g = read_gain_set(std::string(QUADTUNE_SOURCE_DIR) + "/data/gains/untuned/pc.json");
  const auto c = check_theorem1(PcGains::from_vector(ordered_gain_values(g)), kMass);
  for (const auto& x : c) EXPECT_TRUE(x.met) << x.id << ": " << x.lhs << " <= " << x.rhs;
}

TEST(Theorem1Options, DefaultsAreValidAndEpsilonsMustBePositive) {
  EXPECT_EQ(Theorem1Options{}.validate(), std::nullopt);
  Theorem1Options o;
  o.epsilon2 = 0.0;
  EXPECT_EQ(o.validate(), "theorem1.epsilon2 = 0: must be a finite number > 0");
  EXPECT_THROW(check_theorem1(PcGains::paper(), kMass, o), std::invalid_argument);
  EXPECT_THROW(check_theorem1(PcGains::paper(), -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
