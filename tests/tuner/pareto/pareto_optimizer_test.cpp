#include "tuner/pareto/pareto_optimizer.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

PointScore score(std::vector<double> f, double violation = 0.0) { return PointScore{std::move(f), violation}; }

TEST(ConstrainedDomination, BothFeasibleIsParetoDomination) {
  EXPECT_TRUE(constrained_dominates(score({1, 2}), score({2, 2})));
  EXPECT_TRUE(constrained_dominates(score({1, 1}), score({2, 2})));
  EXPECT_FALSE(constrained_dominates(score({2, 2}), score({1, 2})));
  EXPECT_FALSE(constrained_dominates(score({1, 3}), score({2, 2})));  // a trade-off
  EXPECT_FALSE(constrained_dominates(score({2, 2}), score({1, 3})));
  EXPECT_FALSE(constrained_dominates(score({1, 2}), score({1, 2})));  // equal: neither
}

TEST(ConstrainedDomination, AFeasiblePointBeatsAnyInfeasibleOne) {
  EXPECT_TRUE(constrained_dominates(score({100, 100}), score({0, 0}, 1e-9)));
  EXPECT_FALSE(constrained_dominates(score({0, 0}, 1e-9), score({100, 100})));
}

TEST(ConstrainedDomination, OfTwoInfeasiblePointsTheSmallerViolationWins) {
  EXPECT_TRUE(constrained_dominates(score({5, 5}, 0.1), score({0, 0}, 0.2)));
  EXPECT_FALSE(constrained_dominates(score({0, 0}, 0.2), score({5, 5}, 0.1)));
  // Equal violations: neither, whatever the objectives.
  EXPECT_FALSE(constrained_dominates(score({0, 0}, 0.2), score({5, 5}, 0.2)));
  EXPECT_FALSE(constrained_dominates(score({5, 5}, 0.2), score({0, 0}, 0.2)));
}

TEST(ConstrainedDomination, NanCountsAsInfinity) {
  // A NaN objective is worse than any number and equal to +inf.
  EXPECT_TRUE(constrained_dominates(score({1, 1}), score({1, kNaN})));
  EXPECT_FALSE(constrained_dominates(score({1, kNaN}), score({1, 1})));
  EXPECT_FALSE(constrained_dominates(score({1, kNaN}), score({1, kInf})));
  EXPECT_FALSE(constrained_dominates(score({1, kInf}), score({1, kNaN})));
  EXPECT_TRUE(constrained_dominates(score({0, kNaN}), score({1, kInf})));
  // A NaN violation is infeasible and worse than any finite violation.
  EXPECT_FALSE(score({0, 0}, kNaN).feasible());
  EXPECT_TRUE(constrained_dominates(score({9, 9}, 5.0), score({0, 0}, kNaN)));
  EXPECT_FALSE(constrained_dominates(score({0, 0}, kNaN), score({9, 9}, 5.0)));
  EXPECT_FALSE(constrained_dominates(score({0, 0}, kNaN), score({9, 9}, kNaN)));
  EXPECT_TRUE(constrained_dominates(score({9, 9}), score({0, 0}, kNaN)));
}

TEST(Nondominated, KeepsTheFeasibleFrontInIndexOrder) {
  const std::vector<PointScore> s{score({3, 1}), score({2, 2}), score({2, 3}), score({0, 0}, 0.5),
                                  score({1, 3}), score({2, 2}), score({4, 4})};
  // (2, 3) is dominated by (2, 2); the infeasible (0, 0) is out; the duplicate (2, 2) stays.
  EXPECT_EQ(nondominated(s), (std::vector<std::size_t>{0, 1, 4, 5}));
}

TEST(Nondominated, WithoutFeasiblePointsGivesTheSmallestViolations) {
  const std::vector<PointScore> s{score({0, 0}, 0.3), score({5, 5}, 0.1), score({1, 1}, kNaN), score({9, 0}, 0.1)};
  EXPECT_EQ(nondominated(s), (std::vector<std::size_t>{1, 3}));
  EXPECT_TRUE(nondominated(std::vector<PointScore>{}).empty());
}

TEST(ParetoDefaultReference, IsTheNadirPlusATenthOfTheRange) {
  const std::vector<PointScore> s{score({0, 10}), score({2, 4}), score({1, 6}), score({-50, -50}, 1.0)};
  const std::vector<double> ref = pareto_default_reference(s);
  ASSERT_EQ(ref.size(), 2u);
  EXPECT_DOUBLE_EQ(ref[0], 2.2);   // the infeasible point is not counted
  EXPECT_DOUBLE_EQ(ref[1], 10.6);
}

TEST(ParetoDefaultReference, AConstantObjectiveGetsATenthOfItsMagnitude) {
  const std::vector<PointScore> s{score({5, 1}), score({5, 2})};
  EXPECT_DOUBLE_EQ(pareto_default_reference(s)[0], 5.5);
  const std::vector<PointScore> z{score({0.25, 1}), score({0.25, 2}, 0.0)};
  EXPECT_DOUBLE_EQ(pareto_default_reference(z)[0], 0.35);  // |nadir| < 1: 0.1 absolute
}

TEST(ParetoDefaultReference, UsesAllPointsWhenNoneIsFeasibleAndSkipsNonFinite) {
  const std::vector<PointScore> s{score({1, kNaN}, 1.0), score({3, 2}, 2.0), score({kInf, 4}, 3.0)};
  const std::vector<double> ref = pareto_default_reference(s);
  EXPECT_DOUBLE_EQ(ref[0], 3.2);
  EXPECT_DOUBLE_EQ(ref[1], 4.2);
  EXPECT_THROW((void)pareto_default_reference(std::vector<PointScore>{}), std::invalid_argument);
  try {
    (void)pareto_default_reference(std::vector<PointScore>{score({1, kNaN}), score({2, kInf})});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "pareto_default_reference: objective 1 has no finite value among the 2 points: give the reference "
                 "point explicitly");
  }
}

TEST(ParetoFailure, UsesTheOptimizersWording) {
  ParetoResult r;
  r.evaluations = 40;
  try {
    throw std::runtime_error("boom");
  } catch (...) {
    fail_with_current_exception(r, "the objective");
  }
  EXPECT_EQ(r.reason, StopReason::Failed);
  EXPECT_EQ(r.message, "the objective threw after 40 evaluations: boom");
  StopCriteria stop;
  stop.max_evaluations = 100;
  EXPECT_EQ(stop_reason_sentence(r, stop), "the run failed: the objective threw after 40 evaluations: boom");
  r.reason = StopReason::MaxEvaluations;
  r.evaluations = 96;
  EXPECT_EQ(stop_reason_sentence(r, stop), "the evaluation budget of 100 was used (96 evaluations)");
}

}  // namespace
}  // namespace quadtune
