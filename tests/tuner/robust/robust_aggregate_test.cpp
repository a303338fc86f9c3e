// Robust aggregates (docs/robust.md#aggregates) on hand-made numbers.
#include "tuner/robust/robust_aggregate.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

double agg(AggregateKind kind, const std::vector<double>& x, const std::vector<double>& w = {},
           double alpha = 0.9, double kappa = 1.0) {
  AggregateOptions o;
  o.kind = kind;
  o.alpha = alpha;
  o.kappa = kappa;
  return aggregate(o, x, w);
}

const std::vector<double> kCosts = {4.0, 1.0, 3.0, 2.0};  // mean 2.5, population std sqrt(1.25)

TEST(RobustAggregate, Mean) {
  EXPECT_DOUBLE_EQ(agg(AggregateKind::Mean, kCosts), 2.5);
  // Weights 1, 1, 1, 5: (4 + 1 + 3 + 10) / 8.
  EXPECT_DOUBLE_EQ(agg(AggregateKind::Mean, kCosts, {1, 1, 1, 5}), 18.0 / 8.0);
  // Weights are normalised: scaling them changes nothing.
  EXPECT_DOUBLE_EQ(agg(AggregateKind::Mean, kCosts, {2, 2, 2, 10}), 18.0 / 8.0);
}

TEST(RobustAggregate, Worst) {
  EXPECT_DOUBLE_EQ(agg(AggregateKind::Worst, kCosts), 4.0);
  // A zero-weight scenario does not count.
  EXPECT_DOUBLE_EQ(agg(AggregateKind::Worst, kCosts, {0, 1, 1, 1}), 3.0);
}

TEST(RobustAggregate, MeanPlusStd) {
  EXPECT_NEAR(agg(AggregateKind::MeanPlusStd, kCosts), 2.5 + std::sqrt(1.25), 1e-15);
  EXPECT_NEAR(agg(AggregateKind::MeanPlusStd, kCosts, {}, 0.9, 2.0), 2.5 + 2.0 * std::sqrt(1.25),
              1e-15);
  EXPECT_DOUBLE_EQ(agg(AggregateKind::MeanPlusStd, kCosts, {}, 0.9, 0.0), 2.5);
  // Weighted: costs {0, 10} with weights {3, 1}: mean 2.5, variance 0.75*6.25 + 0.25*56.25 = 18.75.
  EXPECT_NEAR(agg(AggregateKind::MeanPlusStd, {0.0, 10.0}, {3, 1}), 2.5 + std::sqrt(18.75), 1e-14);
}

TEST(RobustAggregate, CVaR) {
  // alpha 0.5 of four equal-weight costs: the mean of the worst two, (4 + 3) / 2.
  EXPECT_NEAR(agg(AggregateKind::CVaR, kCosts, {}, 0.5), 3.5, 1e-15);
  // alpha 0.75: the worst quarter is the worst sample.
  EXPECT_NEAR(agg(AggregateKind::CVaR, kCosts, {}, 0.75), 4.0, 1e-15);
  // alpha 0.9: 0.1 of the mass lies inside the worst sample's 0.25.
  EXPECT_NEAR(agg(AggregateKind::CVaR, kCosts, {}, 0.9), 4.0, 1e-14);
  // alpha 0.6: 0.4 of the mass = all of 4 (0.25) and 0.15 of 3: (0.25*4 + 0.15*3) / 0.4.
  EXPECT_NEAR(agg(AggregateKind::CVaR, kCosts, {}, 0.6), (1.0 + 0.45) / 0.4, 1e-14);
  // Small alpha tends to the mean.
  EXPECT_NEAR(agg(AggregateKind::CVaR, kCosts, {}, 1e-12), 2.5, 1e-9);
  // Weighted: weights 1, 1, 1, 5 -> p = 1/8, 1/8, 1/8, 5/8 for costs 4, 1, 3, 2. At alpha 0.5
  // the worst half takes 4 (1/8), 3 (1/8) and 2 (2/8 of its 5/8): (0.5 + 0.375 + 0.5) / 0.5.
  EXPECT_NEAR(agg(AggregateKind::CVaR, kCosts, {1, 1, 1, 5}, 0.5), 2.75, 1e-14);
}

// CVaR is the Rockafellar–Uryasev minimum: check against a brute-force minimisation of
// c + E[(X - c)+] / (1 - alpha) over a fine grid of c.
TEST(RobustAggregate, CVaRIsTheRockafellarUryasevMinimum) {
  const std::vector<double> x = {0.3, 2.0, -1.0, 5.5, 1.25, 0.0, 3.0};
  const std::vector<double> w = {1.0, 0.5, 2.0, 0.25, 1.0, 3.0, 0.75};
  double total = 0.0;
  for (double v : w) total += v;
  for (double alpha : {0.1, 0.33, 0.5, 0.8, 0.95}) {
    double best = INFINITY;
    // The minimiser is one of the sample values (the objective is piecewise linear).
    for (double c : x) {
      double e = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) e += w[i] / total * std::max(0.0, x[i] - c);
      best = std::min(best, c + e / (1.0 - alpha));
    }
    EXPECT_NEAR(agg(AggregateKind::CVaR, x, w, alpha), best, 1e-12) << "alpha " << alpha;
  }
}

TEST(RobustAggregate, OrderingHolds) {
  for (double alpha : {0.2, 0.5, 0.9}) {
    const double cvar = agg(AggregateKind::CVaR, kCosts, {}, alpha);
    EXPECT_LE(agg(AggregateKind::Mean, kCosts), cvar);
    EXPECT_LE(cvar, agg(AggregateKind::Worst, kCosts));
  }
}

TEST(RobustAggregate, SingleScenarioAndNaN) {
  for (auto k : {AggregateKind::Mean, AggregateKind::Worst, AggregateKind::CVaR,
                 AggregateKind::MeanPlusStd})
    EXPECT_DOUBLE_EQ(agg(k, {7.0}), 7.0) << aggregate_kind_name(k);
  EXPECT_TRUE(std::isnan(agg(AggregateKind::Worst, {1.0, NAN, 2.0})));
  EXPECT_TRUE(std::isnan(agg(AggregateKind::CVaR, {1.0, NAN, 2.0})));
}

TEST(RobustAggregate, BadInput) {
  AggregateOptions o;
  o.kind = AggregateKind::CVaR;
  o.alpha = 1.0;
  EXPECT_EQ(o.validate().value_or(""), "objective.cvar_level = 1: must be in (0, 1)");
  o.alpha = 0.0;
  EXPECT_TRUE(o.validate());
  o.alpha = 0.9;
  EXPECT_FALSE(o.validate());
  o.kind = AggregateKind::MeanPlusStd;
  o.kappa = -1.0;
  EXPECT_EQ(o.validate().value_or(""), "objective.kappa = -1: must be finite and >= 0");
  o.kind = AggregateKind::Mean;  // kappa does not matter for the mean
  EXPECT_FALSE(o.validate());

  const AggregateOptions ok;
  EXPECT_THROW((void)aggregate(ok, std::vector<double>{}), std::invalid_argument);
  EXPECT_THROW((void)aggregate(ok, kCosts, std::vector<double>{1, 2}), std::invalid_argument);
  EXPECT_THROW((void)aggregate(ok, kCosts, std::vector<double>{1, -1, 1, 1}),
               std::invalid_argument);
  EXPECT_THROW((void)aggregate(ok, kCosts, std::vector<double>{0, 0, 0, 0}), std::invalid_argument);
}

TEST(RobustAggregate, KindNames) {
  for (auto k : {AggregateKind::Mean, AggregateKind::Worst, AggregateKind::CVaR,
                 AggregateKind::MeanPlusStd})
    EXPECT_EQ(aggregate_kind_table().parse(aggregate_kind_name(k)), k);
  EXPECT_FALSE(aggregate_kind_table().parse("max"));
}

}  // namespace
}  // namespace quadtune
