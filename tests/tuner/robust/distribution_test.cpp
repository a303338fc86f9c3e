// Parameter distributions (docs/robust.md#distributions): the inverse CDF of each kind, its
// support, and the messages of validate().
#include "tuner/robust/distribution.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

DistributionOptions uniform_rel(double nominal, double fraction) {
  DistributionOptions o;
  o.kind = DistributionKind::Uniform;
  o.nominal = nominal;
  o.fraction = fraction;
  return o;
}

DistributionOptions normal_rel(double nominal, double sd, double k = 3.0) {
  DistributionOptions o;
  o.kind = DistributionKind::Normal;
  o.nominal = nominal;
  o.sd = sd;
  o.truncation = k;
  return o;
}

TEST(NormalQuantile, InvertsTheCdf) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-16);
  EXPECT_NEAR(normal_quantile(0.00134989803163009), -3.0, 1e-12);  // Phi(-3)
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-11);
  for (double p : {1e-12, 1e-6, 0.01, 0.02425, 0.1, 0.3, 0.7, 0.9, 0.97575, 0.999999}) {
    const double x = normal_quantile(p);
    const double back = x <= 0.0 ? normal_cdf(x) : 1.0 - normal_cdf(-x);
    EXPECT_NEAR(back / p, 1.0, 1e-13) << "p = " << p;
    // 1 - q is exact for q in [0.5, 1], so this compares the two tails at the same point.
    const double q = 1.0 - p;
    EXPECT_NEAR(normal_quantile(q), -normal_quantile(1.0 - q), 1e-12 * std::max(1.0, std::abs(x)))
        << "p = " << p;
  }
}

TEST(Distribution, UniformRelativeAndAbsolute) {
  const Distribution d(uniform_rel(0.285, 0.2));
  EXPECT_DOUBLE_EQ(d.sample(0.0), 0.285 * 0.8);
  EXPECT_DOUBLE_EQ(d.sample(0.5), 0.285);
  EXPECT_NEAR(d.sample(0.75), 0.285 * 1.1, 1e-15);
  EXPECT_DOUBLE_EQ(d.lower(), 0.285 * 0.8);
  EXPECT_DOUBLE_EQ(d.upper(), 0.285 * 1.2);

  DistributionOptions o;
  o.relative = false;
  o.lo = -2.0;
  o.hi = 3.0;
  const Distribution a(o);
  EXPECT_DOUBLE_EQ(a.sample(0.0), -2.0);
  EXPECT_DOUBLE_EQ(a.sample(0.4), 0.0);
  EXPECT_LE(a.sample(std::nextafter(1.0, 0.0)), 3.0);
  EXPECT_DOUBLE_EQ(a.sample(7.0), 3.0);  // clamped
  EXPECT_EQ(a.describe(), "uniform[-2, 3]");
}

TEST(Distribution, TruncatedNormalIsTheInverseCdf) {
  const Distribution d(normal_rel(2.0, 0.1));  // mean 2, sd 0.2, support [1.4, 2.6]
  EXPECT_NEAR(d.sample(0.5), 2.0, 1e-15);
  EXPECT_NEAR(d.sample(0.0), 1.4, 1e-12);
  EXPECT_NEAR(d.sample(std::nextafter(1.0, 0.0)), 2.6, 1e-12);
  EXPECT_NEAR(d.lower(), 1.4, 1e-15);
  EXPECT_NEAR(d.upper(), 2.6, 1e-15);
  // At u, the truncated CDF (Phi(z) - Phi(-3)) / (Phi(3) - Phi(-3)) must give back u.
  const double t = normal_cdf(-3.0), mass = 1.0 - 2.0 * t;
  for (double u : {0.01, 0.1, 0.25, 0.5, 0.6, 0.9, 0.999}) {
    const double z = (d.sample(u) - 2.0) / 0.2;
    EXPECT_NEAR((normal_cdf(z) - t) / mass, u, 1e-13) << "u = " << u;
    EXPECT_NEAR(d.sample(u) - 2.0, -(d.sample(1.0 - u) - 2.0), 1e-12) << "symmetry, u = " << u;
  }
  // Monte-Carlo moments of a truncated standard normal at k = 3: variance 0.973336.
  DistributionOptions o;
  o.kind = DistributionKind::Normal;
  o.relative = false;
  o.nominal = 0.0;
  o.sd = 1.0;
  const Distribution s(o);
  Rng rng(derive_seed(5, {1}));
  double m1 = 0.0, m2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = s.sample(rng.uniform());
    EXPECT_LE(std::abs(x), 3.0);
    m1 += x;
    m2 += x * x;
  }
  EXPECT_NEAR(m1 / n, 0.0, 0.01);
  EXPECT_NEAR(m2 / n, 0.973336, 0.01);
}

TEST(Distribution, ListIsEquallyLikely) {
  DistributionOptions o;
  o.kind = DistributionKind::List;
  o.nominal = 0.285;
  o.values = {0.8, 1.0, 1.2, 1.4};
  const Distribution d(o);
  EXPECT_DOUBLE_EQ(d.sample(0.0), 0.285 * 0.8);
  EXPECT_DOUBLE_EQ(d.sample(0.2499), 0.285 * 0.8);
  EXPECT_DOUBLE_EQ(d.sample(0.25), 0.285 * 1.0);
  EXPECT_DOUBLE_EQ(d.sample(0.99), 0.285 * 1.4);
  EXPECT_DOUBLE_EQ(d.lower(), 0.285 * 0.8);
  EXPECT_DOUBLE_EQ(d.upper(), 0.285 * 1.4);
  o.relative = false;
  o.values = {3.0, -1.0};
  const Distribution a(o);
  EXPECT_DOUBLE_EQ(a.sample(0.1), 3.0);
  EXPECT_DOUBLE_EQ(a.sample(0.6), -1.0);
  EXPECT_EQ(a.describe(), "list{3, -1}");
}

TEST(Distribution, ValidateRejectsBadParameters) {
  DistributionOptions o = normal_rel(0.285, -1.0);
  o.key = "uncertainty.mass";
  EXPECT_EQ(o.validate().value_or(""), "uncertainty.mass.sd = -1: must be > 0");
  EXPECT_THROW(Distribution{o}, std::invalid_argument);
  o.sd = 0.0;
  EXPECT_TRUE(o.validate());
  o.sd = 0.05;
  o.truncation = 0.0;
  EXPECT_NE(o.validate().value_or("").find("uncertainty.mass.truncation = 0"), std::string::npos);
  o.truncation = 3.0;
  o.positive = true;
  EXPECT_FALSE(o.validate());
  o.sd = 0.4;  // 3 sd reach below zero
  ASSERT_TRUE(o.validate());
  EXPECT_NE(o.validate()->find("uncertainty.mass.sd = 0.4: with truncation 3"), std::string::npos);

  DistributionOptions u = uniform_rel(0.285, 1.0);
  u.key = "uncertainty.mass";
  u.positive = true;
  EXPECT_EQ(u.validate().value_or(""),
            "uncertainty.mass.fraction = 1: must be in [0, 1): the parameter must stay positive");
  u.fraction = -0.1;
  EXPECT_EQ(u.validate().value_or(""), "uncertainty.mass.fraction = -0.1: must be finite and >= 0");
  u.fraction = 0.0;
  EXPECT_FALSE(u.validate());
  u.positive = false;
  u.fraction = 1.5;  // a signed parameter may cross zero
  EXPECT_FALSE(u.validate());
  u.nominal = 0.0;
  EXPECT_EQ(u.validate().value_or(""),
            "uncertainty.mass.nominal = 0: a relative uniform distribution needs a nonzero nominal "
            "(give lo and hi)");

  DistributionOptions a;
  a.key = "uncertainty.k1e";
  a.relative = false;
  a.lo = 2.0;
  a.hi = 2.0;
  EXPECT_EQ(a.validate().value_or(""), "uncertainty.k1e.hi = 2: must be > lo = 2");
  a.lo = 0.0;
  a.hi = 1.0;
  a.positive = true;
  EXPECT_EQ(a.validate().value_or(""),
            "uncertainty.k1e.lo = 0: must be > 0: the parameter must stay positive");

  DistributionOptions l;
  l.key = "uncertainty.Ixx";
  l.kind = DistributionKind::List;
  EXPECT_EQ(l.validate().value_or(""), "uncertainty.Ixx.values: must list at least one value");
  l.values = {1.0, NAN};
  EXPECT_EQ(l.validate().value_or(""), "uncertainty.Ixx.values[1] = nan: must be finite");
  l.values = {1.0, -0.5};
  l.positive = true;
  EXPECT_NE(l.validate().value_or("").find("uncertainty.Ixx.values[1] = -0.5: must be > 0"),
            std::string::npos);
}

TEST(Distribution, KindNames) {
  for (auto k : {DistributionKind::Uniform, DistributionKind::Normal, DistributionKind::List})
    EXPECT_EQ(distribution_kind_table().parse(distribution_kind_name(k)), k);
  EXPECT_FALSE(distribution_kind_table().parse("gaussian"));
}

}  // namespace
}  // namespace quadtune
