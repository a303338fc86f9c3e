#include "trajgen/quintic.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

AxisState random_state(Rng& rng) {
  return {uniform(rng, -5.0, 5.0), uniform(rng, -3.0, 3.0), uniform(rng, -2.0, 2.0)};
}

TEST(QuinticSegment, MeetsBoundaryConditions) {
  Rng rng(derive_seed(20190845, {1}));
  for (int trial = 0; trial < 200; ++trial) {
    const double T = trial == 0 ? 25.0 : uniform(rng, 0.1, 10.0);
    const AxisState a = random_state(rng), b = random_state(rng);
    const QuinticSegment q(T, a, b);
    const AxisSample s0 = q.eval(0.0), s1 = q.eval(T);
    EXPECT_NEAR(s0.q, a.q, 1e-12) << "trial " << trial;
    EXPECT_NEAR(s0.v, a.v, 1e-12) << "trial " << trial;
    EXPECT_NEAR(s0.a, a.a, 1e-12) << "trial " << trial;
    EXPECT_NEAR(s1.q, b.q, 1e-12) << "trial " << trial;
    EXPECT_NEAR(s1.v, b.v, 1e-12) << "trial " << trial;
    EXPECT_NEAR(s1.a, b.a, 1e-12) << "trial " << trial;
  }
}

TEST(QuinticSegment, ZeroBoundaryUnitSegmentIsMinimumJerkPolynomial) {
  const QuinticSegment q = QuinticSegment::rest_to_rest(1.0, 0.0, 1.0);
  const auto c = q.coefficients();
  const double want[6] = {0.0, 0.0, 0.0, 10.0, -15.0, 6.0};
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(c[static_cast<std::size_t>(k)], want[k]) << k;
  for (double s = 0.0; s <= 1.0; s += 0.05) {
    const AxisSample v = q.eval(s);
    EXPECT_NEAR(v.q, 10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5), 1e-14);
    EXPECT_NEAR(v.v, 30 * s * s - 60 * std::pow(s, 3) + 30 * std::pow(s, 4), 1e-13);
    EXPECT_NEAR(v.a, 60 * s - 180 * s * s + 120 * std::pow(s, 3), 1e-12);
    EXPECT_NEAR(v.j, 60 - 360 * s + 360 * s * s, 1e-11);
  }
}

TEST(QuinticSegment, CoefficientsSolveTheSixBySixSystem) {
  Rng rng(derive_seed(20190845, {2}));
  for (int trial = 0; trial < 20; ++trial) {
    const double T = uniform(rng, 0.5, 5.0);
    const AxisState a = random_state(rng), b = random_state(rng);
    Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
    for (int k = 0; k < 6; ++k) {
      M(3, k) = std::pow(T, k);
      if (k >= 1) M(4, k) = k * std::pow(T, k - 1);
      if (k >= 2) M(5, k) = k * (k - 1) * std::pow(T, k - 2);
    }
    M(0, 0) = 1.0;
    M(1, 1) = 1.0;
    M(2, 2) = 2.0;
    Eigen::Matrix<double, 6, 1> rhs;
    rhs << a.q, a.v, a.a, b.q, b.v, b.a;
    const Eigen::Matrix<double, 6, 1> c = M.fullPivLu().solve(rhs);
    const auto got = QuinticSegment(T, a, b).coefficients();
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(got[static_cast<std::size_t>(k)], c[k], 1e-9 * (1.0 + std::abs(c[k])))
          << "trial " << trial << " k " << k;
  }
}

TEST(QuinticSegment, DerivativesMatchFiniteDifferences) {
  Rng rng(derive_seed(20190845, {3}));
  const double h = 1e-5;
  for (int trial = 0; trial < 20; ++trial) {
    const double T = uniform(rng, 0.5, 6.0);
    const QuinticSegment q(T, random_state(rng), random_state(rng));
    for (int i = 1; i < 10; ++i) {
      const double t = T * i / 10.0;
      const AxisSample m = q.eval(t - h), c = q.eval(t), p = q.eval(t + h);
      EXPECT_NEAR(c.v, (p.q - m.q) / (2 * h), 1e-6 * (1.0 + std::abs(c.v)));
      EXPECT_NEAR(c.a, (p.v - m.v) / (2 * h), 1e-6 * (1.0 + std::abs(c.a)));
      EXPECT_NEAR(c.j, (p.a - m.a) / (2 * h), 1e-6 * (1.0 + std::abs(c.j)));
    }
  }
}

TEST(QuinticSegment, HoldsEndPositionsAtRestOutsideItsInterval) {
  const QuinticSegment q(2.0, AxisState{1.0, 0.5, -0.2}, AxisState{3.0, 1.0, 0.4});
  const AxisSample before = q.eval(-0.1), after = q.eval(2.5);
  EXPECT_EQ(before.q, 1.0);
  EXPECT_EQ(after.q, 3.0);
  for (const AxisSample& s : {before, after}) {
    EXPECT_EQ(s.v, 0.0);
    EXPECT_EQ(s.a, 0.0);
    EXPECT_EQ(s.j, 0.0);
  }
  // At the end itself the polynomial still gives the end rates.
  EXPECT_NEAR(q.eval(2.0).v, 1.0, 1e-12);
  EXPECT_NEAR(q.eval(2.0).a, 0.4, 1e-12);
}

TEST(QuinticSegment, RejectsNonPositiveOrNonFiniteInput) {
  try {
    (void)QuinticSegment::rest_to_rest(0.0, 0.0, 1.0);
    FAIL() << "T = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "quintic segment: T = 0: must be finite and > 0");
  }
  try {
    (void)QuinticSegment(1.0, AxisState{0.0, NAN, 0.0}, AxisState{});
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "quintic segment: start.v = nan: must be finite");
  }
}

}  // namespace
}  // namespace quadtune
