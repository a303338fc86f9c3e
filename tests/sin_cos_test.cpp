// sin_cos against the C library: within 1 ulp on [-pi/4, pi/4], the library's own values
// outside it, and the special values.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "core/sin_cos.hpp"

namespace quadtune {
namespace {

std::int64_t ulps_apart(double a, double b) {
  std::int64_t ia = 0, ib = 0;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return ia > ib ? ia - ib : ib - ia;  // same sign here: both results are on one side of 0
}

TEST(SinCos, IsWithinOneUlpOfTheLibraryOnTheQuarterPeriod) {
  Rng rng(derive_seed(3, {0x51}));
  std::int64_t worst_s = 0, worst_c = 0;
  for (int i = 0; i < 400000; ++i) {
    // Angles of every scale the simulation sees, from 1e-12 rad to pi/4.
    const double scale = std::pow(10.0, -12.0 * rng.uniform());
    const double x = (2.0 * rng.uniform() - 1.0) * 0.7853981633974483 * scale;
    const SinCos sc = sin_cos(x);
    worst_s = std::max(worst_s, ulps_apart(sc.s, std::sin(x)));
    worst_c = std::max(worst_c, ulps_apart(sc.c, std::cos(x)));
  }
  EXPECT_LE(worst_s, 1);
  EXPECT_LE(worst_c, 1);
}

TEST(SinCos, UsesTheLibraryOutsideTheQuarterPeriod) {
  for (double x : {0.7853981633974484, -1.0, 1.2, 3.0, -10.0, 1e6}) {
    EXPECT_EQ(sin_cos(x).s, std::sin(x)) << x;
    EXPECT_EQ(sin_cos(x).c, std::cos(x)) << x;
  }
}

TEST(SinCos, KeepsSignedZeroAndPropagatesNaN) {
  EXPECT_EQ(sin_cos(0.0).s, 0.0);
  EXPECT_EQ(sin_cos(0.0).c, 1.0);
  EXPECT_TRUE(std::signbit(sin_cos(-0.0).s));
  EXPECT_TRUE(std::isnan(sin_cos(std::numeric_limits<double>::quiet_NaN()).s));
  EXPECT_TRUE(std::isnan(sin_cos(std::numeric_limits<double>::infinity()).c));
}

}  // namespace
}  // namespace quadtune
