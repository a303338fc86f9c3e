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

TEST(SinCos2, EqualsTwoSinCosCallsBitForBit) {
  Rng rng(derive_seed(3, {0x52}));
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  long mismatches = 0;
  for (int i = 0; i < 200000; ++i) {
    // Mostly inside the kernel's range, sometimes outside or tiny, so both paths are taken.
    const double x0 = (2.0 * rng.uniform() - 1.0) * (i % 7 == 0 ? 3.0 : 0.79) *
                      std::pow(10.0, -10.0 * rng.uniform() * (i % 5 == 0));
    const double x1 = (2.0 * rng.uniform() - 1.0) * (i % 11 == 0 ? 3.0 : 0.79);
    SinCos a, b;
    sin_cos2(x0, x1, a, b);
    const SinCos a1 = sin_cos(x0), b1 = sin_cos(x1);
    mismatches += !same(a.s, a1.s) + !same(a.c, a1.c) + !same(b.s, b1.s) + !same(b.c, b1.c);
  }
  EXPECT_EQ(mismatches, 0);
  SinCos a, b;
  sin_cos2(-0.0, std::numeric_limits<double>::quiet_NaN(), a, b);
  EXPECT_TRUE(std::signbit(a.s));
  EXPECT_TRUE(std::isnan(b.s));
}

}  // namespace
}  // namespace quadtune
