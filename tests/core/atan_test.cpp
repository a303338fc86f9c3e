// atan_kernel (core/atan.hpp): fdlibm's atan with its branches as selects, the same on double
// and on lanes, within 1 ulp of the C library's atan everywhere, exact at the special values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/atan.hpp"
#include "core/lanes.hpp"

namespace quadtune {
namespace {

double ulps_apart(double a, double b) {
  if (a == b) return 0.0;
  return std::abs(a - b) / (std::nextafter(std::abs(b), INFINITY) - std::abs(b));
}

TEST(AtanKernel, WithinOneUlpOfTheCLibraryOnEveryInterval) {
  std::mt19937_64 rng(5);
  // Log-uniform magnitudes from 2^-30 to 2^70 cover the tiny, the four transformed intervals
  // and the huge branch; both signs.
  std::uniform_real_distribution<double> e(-30.0, 70.0);
  int differ = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = std::exp2(e(rng)) * (i % 2 ? -1.0 : 1.0);
    const double k = atan_kernel(x), c = std::atan(x);
    ASSERT_LE(ulps_apart(k, c), 1.0) << "x = " << x;
    differ += k != c;
  }
  EXPECT_LT(differ, 200000 / 10) << "more last-bit differences than expected";
}

TEST(AtanKernel, SpecialValues) {
  EXPECT_EQ(atan_kernel(0.0), 0.0);
  EXPECT_TRUE(std::signbit(atan_kernel(-0.0)));
  EXPECT_EQ(atan_kernel(INFINITY), std::atan(INFINITY));
  EXPECT_EQ(atan_kernel(-INFINITY), std::atan(-INFINITY));
  EXPECT_TRUE(std::isnan(atan_kernel(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_EQ(atan_kernel(1.0), std::atan(1.0));
  EXPECT_EQ(atan_kernel(1e-300), 1e-300);
}

TEST(AtanKernel, EachLaneIsTheScalarResult) {
  Lanes<8> x;
  const double v[8] = {0.3, -0.5, 0.7, -1.0, 1.5, -3.0, 1e30, -2e-28};
  for (int i = 0; i < 8; ++i) x.set(i, v[i]);
  const Lanes<8> r = atan_kernel(x);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r[i], atan_kernel(v[i])) << v[i];
}

}  // namespace
}  // namespace quadtune
