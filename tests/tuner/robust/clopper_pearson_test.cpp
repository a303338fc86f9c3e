// Clopper–Pearson bounds (docs/robust.md#failure-probability): closed form at k = 0, values
// computed independently (exact binomial sums in python, math only), the binomial CDF against
// direct summation, and the coverage of the bound on a known failure rate.
#include "tuner/robust/clopper_pearson.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

double direct_cdf(std::uint64_t k, std::uint64_t n, double p) {
  double sum = 0.0;
  for (std::uint64_t j = 0; j <= k; ++j) {
    const double log_c = std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0);
    sum += std::exp(log_c + j * std::log(p) + (n - j) * std::log1p(-p));
  }
  return sum;
}

TEST(ClopperPearson, NoFailuresIsTheClosedForm) {
  EXPECT_NEAR(clopper_pearson_upper(0, 1000), 1.0 - std::pow(0.05, 1.0 / 1000.0), 1e-15);
  EXPECT_NEAR(clopper_pearson_upper(0, 1000), 0.002991249545, 1e-12);
  EXPECT_NEAR(clopper_pearson_upper(0, 10), 0.2588655508930523, 1e-14);
  EXPECT_EQ(clopper_pearson_lower(0, 10), 0.0);
}

TEST(ClopperPearson, KnownValues) {
  // Upper, one-sided 95 %; reference bisection on exact binomial sums.
  EXPECT_NEAR(clopper_pearson_upper(1, 10), 0.39416330243650466, 1e-12);
  EXPECT_NEAR(clopper_pearson_upper(5, 100), 0.10225337764327452, 1e-12);
  EXPECT_NEAR(clopper_pearson_upper(3, 20), 0.3436638043142818, 1e-12);
  EXPECT_NEAR(clopper_pearson_upper(10, 1000), 0.016903175120562552, 1e-12);
  EXPECT_NEAR(clopper_pearson_upper(2, 200), 0.03114259941408376, 1e-12);
  EXPECT_EQ(clopper_pearson_upper(7, 7), 1.0);
  // Other levels: one-sided 97.5 % is the upper end of the two-sided 95 % interval.
  EXPECT_NEAR(clopper_pearson_upper(5, 100, 0.975), 0.11283491110546279, 1e-12);
  EXPECT_NEAR(clopper_pearson_upper(5, 100, 0.99), 0.12585173069767858, 1e-12);
  // Lower, one-sided 95 %.
  EXPECT_NEAR(clopper_pearson_lower(1, 10), 0.005116196891823688, 1e-12);
  EXPECT_NEAR(clopper_pearson_lower(5, 100), 0.019905563662171832, 1e-12);
  EXPECT_NEAR(clopper_pearson_lower(3, 20), 0.042169407885778554, 1e-12);
  EXPECT_NEAR(clopper_pearson_lower(7, 7), std::pow(0.05, 1.0 / 7.0), 1e-15);
}

TEST(ClopperPearson, BinomialCdfMatchesDirectSum) {
  for (std::uint64_t n : {1u, 5u, 37u, 200u, 1000u}) {
    for (double p : {1e-4, 0.003, 0.02, 0.3, 0.5, 0.9}) {
      for (std::uint64_t k : {0ul, 1ul, n / 3, n / 2, n - 1}) {
        if (k > n) continue;
        const double ref = direct_cdf(k, n, p);
        EXPECT_NEAR(binomial_cdf(k, n, p), ref, 1e-12 + 1e-10 * ref)
            << "k " << k << " n " << n << " p " << p;
      }
    }
  }
  EXPECT_EQ(binomial_cdf(5, 5, 0.3), 1.0);
  // I_x(a, b) with integer a, b is P(Binomial(a + b - 1, x) >= a): here P(Bin(4, 0.4) >= 2).
  EXPECT_NEAR(regularized_incomplete_beta(2.0, 3.0, 0.4), 0.5248, 1e-14);
}

TEST(ClopperPearson, BoundSolvesItsEquationForLargeRuns) {
  for (std::uint64_t k : {1ul, 10ul, 250ul}) {
    const std::uint64_t n = 100000;
    const double u = clopper_pearson_upper(k, n);
    EXPECT_NEAR(binomial_cdf(k, n, u), 0.05, 1e-9) << "k " << k;
    EXPECT_GT(u, static_cast<double>(k) / n);
  }
}

// With p = 0.02 and 200 runs per trial, the bound must cover p in at least 95 % of trials. The
// exact coverage for these n and p is 0.98241 (sum of the binomial probabilities of the k
// whose bound is >= p; computed here too); 4000 seeded trials estimate it with a standard
// error of 0.0021, so the test asks for >= 0.95 and agreement with the exact value to 0.01.
TEST(ClopperPearson, CoversAKnownFailureRate) {
  const double p = 0.02;
  const std::uint64_t n = 200;
  double exact = 0.0;
  for (std::uint64_t k = 0; k <= n; ++k) {
    if (clopper_pearson_upper(k, n) >= p)
      exact += direct_cdf(k, n, p) - (k ? direct_cdf(k - 1, n, p) : 0.0);
  }
  EXPECT_NEAR(exact, 0.9824120533942752, 1e-9);

  const int trials = 4000;
  int covered = 0;
  for (int t = 0; t < trials; ++t) {
    Rng rng(derive_seed(2026, {12, static_cast<std::uint64_t>(t)}));
    std::uint64_t failures = 0;
    for (std::uint64_t r = 0; r < n; ++r) failures += rng.uniform() < p ? 1 : 0;
    covered += clopper_pearson_upper(failures, n) >= p ? 1 : 0;
  }
  const double coverage = static_cast<double>(covered) / trials;
  EXPECT_GE(coverage, 0.95);
  EXPECT_NEAR(coverage, exact, 0.01);
}

TEST(ClopperPearson, FailureBoundAndBadInput) {
  const FailureBound b = failure_bound(5, 100);
  EXPECT_EQ(b.failures, 5u);
  EXPECT_EQ(b.runs, 100u);
  EXPECT_DOUBLE_EQ(b.estimate, 0.05);
  EXPECT_NEAR(b.upper, 0.10225337764327452, 1e-12);
  EXPECT_NEAR(b.lower, 0.019905563662171832, 1e-12);

  ClopperPearsonOptions o;
  o.confidence = 1.0;
  EXPECT_EQ(o.validate().value_or(""), "validation.confidence = 1: must be in (0, 1)");
  EXPECT_THROW((void)failure_bound(1, 10, o), std::invalid_argument);
  EXPECT_THROW((void)clopper_pearson_upper(1, 0), std::invalid_argument);
  EXPECT_THROW((void)clopper_pearson_upper(11, 10), std::invalid_argument);
  EXPECT_THROW((void)clopper_pearson_upper(1, 10, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
