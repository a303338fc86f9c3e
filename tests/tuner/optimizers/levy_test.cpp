#include "tuner/optimizers/levy.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

TEST(Levy, MantegnaSigmaForBetaOneAndAHalfIs0_6965745) {
  EXPECT_NEAR(mantegna_sigma_u(1.5), 0.6965745, 1e-6);
}

TEST(Levy, MantegnaSigmaForBetaOneIsOne) {
  // Gamma(2) sin(pi/2) / (Gamma(1) 1 2^0) = 1: the Cauchy case.
  EXPECT_NEAR(mantegna_sigma_u(1.0), 1.0, 1e-12);
}

TEST(Levy, SameSeedGivesTheSameSteps) {
  Rng a(42), b(42), c(43);
  const double s = mantegna_sigma_u(1.5);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = levy_step(a, 1.5, s);
    EXPECT_EQ(x, levy_step(b, 1.5, s));
    differs = differs || x != levy_step(c, 1.5, s);
  }
  EXPECT_TRUE(differs);
}

// For beta = 1.5: P(|step| > s) ~ 0.399 s^-1.5 in the tail (the small-|v| limit), and the
// median |step| is 0.631.
TEST(Levy, StepsHaveTheMantegnaDistributionForBetaOneAndAHalf) {
  constexpr int kN = 1'000'000;
  const double beta = 1.5;
  const double sigma = mantegna_sigma_u(beta);
  Rng rng(2009);
  std::vector<double> a(kN);
  for (double& x : a) x = std::abs(levy_step(rng, beta, sigma));

  long over10 = 0, over100 = 0;
  for (double x : a) {
    over10 += x > 10.0;
    over100 += x > 100.0;
  }
  EXPECT_NEAR(static_cast<double>(over10) / kN, 0.0126, 0.1 * 0.0126);
  EXPECT_NEAR(static_cast<double>(over100) / kN, 4e-4, 0.25 * 4e-4);

  std::sort(a.begin(), a.end(), std::greater<>());
  EXPECT_NEAR(a[kN / 2], 0.631, 0.01);

  // Hill estimator of the tail index on the top 1 %.
  const int k = kN / 100;
  double sum = 0.0;
  for (int i = 0; i < k; ++i) sum += std::log(a[static_cast<std::size_t>(i)]) - std::log(a[static_cast<std::size_t>(k)]);
  const double tail_index = k / sum;
  EXPECT_NEAR(tail_index, 1.5, 0.15);
}

}  // namespace
}  // namespace quadtune
