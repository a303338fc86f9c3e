#include "tuner/optimizers/implicit_filtering.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "optimizer_runs.hpp"

namespace quadtune {
namespace {

using Recorder = testing::BatchRecorder;
StopCriteria evals(long n) { return testing::evaluations_budget(n); }

/// A separable quadratic with its minimum at c and a different curvature per coordinate.
double bowl(const Eigen::VectorXd& x, const Eigen::VectorXd& c) {
  double f = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) f += (1.0 + i) * (x[i] - c[i]) * (x[i] - c[i]);
  return f;
}

TEST(ImplicitFiltering, AsksForTheStartThenAStencilOfTwoNPointsThenItsLinePoints) {
  // Three coordinates, within one block of 4: the stencil is all 2n points.
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(3, 0.6);
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFilteringOptions o;
  o.scale = 0.05;
  ImplicitFiltering m(o);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(3, 0.5);
  (void)m.minimize(r.objective(), 3, x0, evals(1 + 6 + 2), {});
  ASSERT_EQ(r.batches.size(), 3u);
  EXPECT_EQ(r.batches[0], std::vector<Eigen::VectorXd>{x0});
  ASSERT_EQ(r.batches[1].size(), 6u);
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd minus = x0, plus = x0;
    minus[i] -= 0.05;
    plus[i] += 0.05;
    EXPECT_EQ(r.batches[1][2 * i], minus);
    EXPECT_EQ(r.batches[1][2 * i + 1], plus);
  }
  EXPECT_EQ(r.batches[2].size(), 2u) << "line_points: t = 1 and 1/2";
}

/// The coordinates where two points differ.
std::vector<int> differing(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  std::vector<int> out;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) out.push_back(static_cast<int>(i));
  return out;
}

TEST(ImplicitFiltering, TakesTheBlocksInTurnEveryThirdCoordinateTogetherAtFirst) {
  // Six coordinates in blocks of 2: three blocks, {0, 3}, {1, 4}, {2, 5}.
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(6, 0.7);
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFilteringOptions o;
  o.block = 2;
  ImplicitFiltering m(o);
  (void)m.minimize(r.objective(), 6, Eigen::VectorXd::Constant(6, 0.5), evals(1 + 4 + 2 + 4 + 5 + 4), {});
  ASSERT_EQ(r.batches.size(), 6u);  // start, then per block a stencil and its line
  const int blocks[3][2] = {{0, 3}, {1, 4}, {2, 5}};
  for (int k = 0; k < 3; ++k) {
    const std::vector<Eigen::VectorXd>& stencil = r.batches[1 + 2 * k];
    ASSERT_EQ(stencil.size(), 4u) << "2 x 2 points";
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(differing(stencil[2 * j], stencil[2 * j + 1]), std::vector<int>{blocks[k][j]});
      EXPECT_NEAR(stencil[2 * j + 1][blocks[k][j]] - stencil[2 * j][blocks[k][j]], 0.2, 1e-12) << "+-h";
    }
  }
}

TEST(ImplicitFiltering, AfterACycleTheCoordinatesThatMovedMostGoTogether) {
  // Four coordinates in blocks of 2: {0, 2}, then {1, 3}. Coordinates 0 to 2 start at their
  // minimum, coordinate 3 does not: after the first cycle only 3 has moved, so the next cycle
  // takes {3, 0} (3 first, then the others in their order before: 0, 2, 1), then {2, 1}.
  // Scales and centres exact in binary, so the slopes at a minimum are exactly 0.
  const Eigen::VectorXd c = (Eigen::VectorXd(4) << 0.5, 0.5, 0.5, 0.9).finished();
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFilteringOptions o;
  o.block = 2;
  o.scale = 0.125;
  ImplicitFiltering m(o);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 0.5);
  (void)m.minimize(r.objective(), 4, x0, evals(1 + 4 + 4 + 2 + 4 + 5 + 4), {});
  // start; {0, 2}: a stencil and no line (a zero step); {1, 3}: a stencil and its line; {3, 0}
  // and its line (with the pattern points); {2, 1}.
  ASSERT_EQ(r.batches.size(), 7u);
  EXPECT_EQ(differing(r.batches[1][0], x0), std::vector<int>{0});
  EXPECT_EQ(differing(r.batches[1][2], x0), std::vector<int>{2});
  EXPECT_EQ(differing(r.batches[2][0], x0), std::vector<int>{1});
  EXPECT_EQ(differing(r.batches[2][2], x0), std::vector<int>{3});
  ASSERT_EQ(r.batches[3].size(), 2u) << "the line of {1, 3}";
  const Eigen::VectorXd x1 = r.batches[3][0];  // t = 1, coordinate 3 by 2h: the best
  EXPECT_EQ(x1, (Eigen::VectorXd(4) << 0.5, 0.5, 0.5, 0.75).finished());
  EXPECT_EQ(differing(r.batches[4][0], x1), std::vector<int>{3});
  EXPECT_EQ(differing(r.batches[4][2], x1), std::vector<int>{0});
  Eigen::VectorXd x2 = r.batches[6][0];  // the centre after {3, 0}'s line: coordinate 2 is still 0.5
  x2[2] = 0.5;
  EXPECT_EQ(differing(r.batches[6][0], x2), std::vector<int>{2});
  EXPECT_EQ(differing(r.batches[6][2], x2), std::vector<int>{1});
}

TEST(ImplicitFiltering, ACoordinateWhoseTwoStencilPointsFailHalvesItsOwnScale) {
  // Coordinate 0 starts at its minimum, coordinate 1 does not: after the first stencil h_0 is
  // 1/16 and h_1 still 1/8 (exact in binary). Coordinate 1's step is capped at 2 h_1 = 1/4.
  const Eigen::VectorXd c = (Eigen::VectorXd(2) << 0.5, 0.9).finished();
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFilteringOptions o;
  o.scale = 0.125;
  (void)ImplicitFiltering(o).minimize(r.objective(), 2, Eigen::VectorXd::Constant(2, 0.5), evals(1 + 4 + 2 + 4), {});
  ASSERT_EQ(r.batches.size(), 4u);
  const Eigen::VectorXd x1 = r.batches[2][0];
  EXPECT_EQ(x1, (Eigen::VectorXd(2) << 0.5, 0.75).finished());
  EXPECT_EQ(r.batches[3][1] - x1, (Eigen::VectorXd(2) << 0.0625, 0.0).finished());
  EXPECT_EQ(r.batches[3][3] - x1, (Eigen::VectorXd(2) << 0.0, 0.125).finished());
}

TEST(ImplicitFiltering, OneStepReachesTheMinimumOfASeparableQuadratic) {
  // Each coordinate's parabola is exact, so the full step t = 1 lands on c (to rounding):
  // c lies within 2h = 0.2 of the start, the model's reach.
  const Eigen::VectorXd c = (Eigen::VectorXd(4) << 0.55, 0.68, 0.45, 0.62).finished();
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFiltering m({});
  const OptimizerResult res = m.minimize(r.objective(), 4, Eigen::VectorXd::Constant(4, 0.5), evals(1 + 8 + 2), {});
  EXPECT_LT(res.best_cost, 1e-20);
  EXPECT_LT((res.best_unit - c).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_EQ(res.best_unit, r.batches[2][0]) << "the best is the line's first point, t = 1";
}

TEST(ImplicitFiltering, AStencilThatFindsNothingBetterHalvesTheScaleUntilItConverges) {
  // Started at the minimum of a symmetric bowl, with scales exact in binary: every stencil
  // fails, its slope is exactly 0 (no line points), and h = 1/8, 1/16, ... until below 1e-3.
  Recorder r{[](const Eigen::VectorXd& x) { return (x.array() - 0.5).square().sum(); }, {}, {}};
  ImplicitFilteringOptions o;
  o.scale = 0.125;
  o.min_scale = 1e-3;
  ImplicitFiltering m(o);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(2, 0.5);
  const OptimizerResult res = m.minimize(r.objective(), 2, c, evals(10000), {});
  EXPECT_EQ(res.reason, StopReason::Converged) << res.message;
  // 0.125 / 2^k >= 1e-3 for k = 0..6: seven stencils after the start.
  ASSERT_EQ(r.batches.size(), 8u);
  double h = 0.125;
  for (std::size_t b = 1; b < r.batches.size(); ++b, h *= 0.5) {
    ASSERT_EQ(r.batches[b].size(), 4u);
    EXPECT_EQ(r.batches[b][1][0] - 0.5, h) << "stencil " << b;
  }
  EXPECT_EQ(res.best_unit, c);
}

TEST(ImplicitFiltering, UsesTheWholeBudgetAndNoMore) {
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(5, 0.3);
  for (long budget : {1L, 7L, 11L, 15L, 16L, 37L, 200L}) {
    Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c) + std::sin(40.0 * x[0]) * 1e-3; }, {}, {}};
    ImplicitFiltering m({});
    const OptimizerResult res = m.minimize(r.objective(), 5, std::nullopt, evals(budget), {});
    EXPECT_EQ(res.evaluations, budget);
    EXPECT_EQ(res.reason, StopReason::MaxEvaluations) << res.message;
    EXPECT_FALSE(r.outside);
  }
}

TEST(ImplicitFiltering, ABatchSizeSplitsTheStencilButAsksTheSamePoints) {
  const Eigen::VectorXd c = (Eigen::VectorXd(6) << 0.1, 0.9, 0.4, 0.0, 1.0, 0.7).finished();
  const auto f = [&](const Eigen::VectorXd& x) { return bowl(x, c) + 0.01 * std::cos(25.0 * x.sum()); };
  Recorder whole{f, {}, {}}, split{f, {}, {}};
  ImplicitFilteringOptions o;
  const OptimizerResult a = ImplicitFiltering(o).minimize(whole.objective(), 6, std::nullopt, evals(400), {});
  o.batch = 5;
  const OptimizerResult b = ImplicitFiltering(o).minimize(split.objective(), 6, std::nullopt, evals(400), {});
  std::vector<Eigen::VectorXd> pa, pb;
  for (const auto& batch : whole.batches) pa.insert(pa.end(), batch.begin(), batch.end());
  for (const auto& batch : split.batches) {
    EXPECT_LE(batch.size(), 5u);
    pb.insert(pb.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_EQ(a.best_unit, b.best_unit);
  EXPECT_GT(split.batches.size(), whole.batches.size());
}

TEST(ImplicitFiltering, AfterAMoveTheLineAlsoTriesTheStepPlusOneTwoAndFourTimesThatMove) {
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(2, 0.95);
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFilteringOptions o;
  o.scale = 0.05;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(2, 0.2);
  (void)ImplicitFiltering(o).minimize(r.objective(), 2, x0, evals(1 + 4 + 2 + 4 + 5), {});
  ASSERT_EQ(r.batches.size(), 5u);
  EXPECT_EQ(r.batches[2].size(), 2u) << "no move yet: the line alone";
  ASSERT_EQ(r.batches[4].size(), 5u);
  // The first move went to x1 = x0 + 2h per coordinate (the line's t = 1 point); the second
  // step s is again 2h, so the pattern points are x1 + s + k (x1 - x0).
  const Eigen::VectorXd x1 = r.batches[2][0];
  ASSERT_EQ(r.batches[3][1], (Eigen::VectorXd(2) << x1[0] + 0.05, x1[1]).finished()) << "the stencil is around x1";
  const Eigen::VectorXd s = r.batches[4][0] - x1, m = x1 - x0;
  for (int k = 0; k < 3; ++k) {
    const double times = k == 0 ? 1.0 : k == 1 ? 2.0 : 4.0;
    EXPECT_LT((r.batches[4][2 + k] - (x1 + s + times * m).cwiseMin(1.0)).norm(), 1e-15) << k;
  }
}

TEST(ImplicitFiltering, AStepIsAtMostTwiceTheScalePerCoordinate) {
  // The minimum far away: the line's first point moves each coordinate by 2h exactly.
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(3, 0.95);
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFilteringOptions o;
  o.scale = 0.05;
  (void)ImplicitFiltering(o).minimize(r.objective(), 3, Eigen::VectorXd::Constant(3, 0.2), evals(1 + 6 + 2), {});
  ASSERT_EQ(r.batches.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.batches[2][0][i], 0.3, 1e-12);
}

TEST(ImplicitFiltering, AtAFaceTheStencilStaysInsideAndStillConverges) {
  // The minimum on the lower face of coordinate 0 and the upper face of coordinate 1.
  const Eigen::VectorXd c = (Eigen::VectorXd(2) << -0.2, 1.3).finished();
  Recorder r{[&](const Eigen::VectorXd& x) { return bowl(x, c); }, {}, {}};
  ImplicitFiltering m({});
  const OptimizerResult res = m.minimize(r.objective(), 2, Eigen::VectorXd::Constant(2, 0.5), evals(300), {});
  EXPECT_FALSE(r.outside);
  EXPECT_NEAR(res.best_unit[0], 0.0, 1e-9);
  EXPECT_NEAR(res.best_unit[1], 1.0, 1e-9);
}

TEST(ImplicitFiltering, InfiniteAndNanCostsAreSteppedAround) {
  // Diverged runs (NaN, +inf) on part of the cube: the run never steps to one.
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(3, 0.8);
  Recorder r{[&](const Eigen::VectorXd& x) {
               if (x[1] > 0.85) return std::numeric_limits<double>::quiet_NaN();
               if (x[2] > 0.85) return std::numeric_limits<double>::infinity();
               return bowl(x, c);
             },
             {},
             {}};
  ImplicitFiltering m({});
  const OptimizerResult res = m.minimize(r.objective(), 3, Eigen::VectorXd::Constant(3, 0.5), evals(500), {});
  EXPECT_TRUE(std::isfinite(res.best_cost));
  EXPECT_LT(res.best_cost, bowl(Eigen::VectorXd::Constant(3, 0.5), c) / 10.0);
}

TEST(ImplicitFiltering, IsDeterministic) {
  const auto f = [](const Eigen::VectorXd& x) { return (x.array() - 0.3).square().sum() + 0.1 * std::sin(9.0 * x[0]); };
  Recorder a{f, {}, {}}, b{f, {}, {}};
  const OptimizerResult x = ImplicitFiltering({}).minimize(a.objective(), 4, std::nullopt, evals(250), {});
  const OptimizerResult y = ImplicitFiltering({}).minimize(b.objective(), 4, std::nullopt, evals(250), {});
  testing::expect_same_optimizer_run(x, y);
  EXPECT_EQ(a.batches, b.batches);
}

TEST(ImplicitFiltering, RejectsBadOptionsByNameWhenConstructed) {
  const auto message = [](ImplicitFilteringOptions o) {
    try {
      ImplicitFiltering f(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  ImplicitFilteringOptions o;
  EXPECT_EQ(o.validate(), std::nullopt);
  EXPECT_EQ(message(o), "accepted");
  o.scale = 0.0;
  EXPECT_THAT(message(o), ::testing::HasSubstr("implicit_filtering.scale = 0"));
  o = {};
  o.scale = 0.6;  // a stencil point would leave the box from the centre
  EXPECT_THAT(message(o), ::testing::HasSubstr("implicit_filtering.scale = 0.6"));
  o = {};
  o.min_scale = 0.0;
  EXPECT_THAT(message(o), ::testing::HasSubstr("implicit_filtering.min_scale = 0"));
  o = {};
  o.line_points = 0;
  EXPECT_THAT(message(o), ::testing::HasSubstr("implicit_filtering.line_points = 0"));
  o = {};
  o.batch = -1;
  EXPECT_THAT(message(o), ::testing::HasSubstr("implicit_filtering.batch = -1"));
}

}  // namespace
}  // namespace quadtune
