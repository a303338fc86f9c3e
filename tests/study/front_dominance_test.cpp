// The rule behind the --pareto findings' "who dominates where" (study/front_dominance.hpp),
// specified on hand-made fronts whose answers can be worked out by hand.
#include "study/front_dominance.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace quadtune {
namespace {

using Points = std::vector<std::array<double, 2>>;

TEST(FrontCost, IsTheLowestPowerAmongThePointsThatTrackAtLeastThatWell) {
  const Points f = {{1.0, 9.0}, {2.0, 5.0}, {4.0, 2.0}};
  EXPECT_FALSE(front_cost_at(f, 0.5).has_value());
  EXPECT_DOUBLE_EQ(*front_cost_at(f, 1.0), 9.0);  // x <= X: the level itself counts
  EXPECT_DOUBLE_EQ(*front_cost_at(f, 3.9), 5.0);
  EXPECT_DOUBLE_EQ(*front_cost_at(f, 100.0), 2.0);
}

// A reaches lower tracking (from 1), B is cheaper once it reaches (from 2.5). Below 2.5 only A
// reaches; the overlap is [2.5, 6] (the second smallest start, the second largest end: A ends
// at 6, B at 8); the points' x in it are 2.5, 3, 4, 5, 6, whose 25th, 50th and 75th
// percentiles are 3, 4 and 5.
TEST(CompareFronts, NamesTheLeaderAndItsMarginAtThePercentilesOfTheOverlap) {
  const std::vector<NamedFront> fronts = {
      {"A", {{1.0, 10.0}, {2.0, 8.0}, {4.0, 6.0}, {6.0, 5.0}}},
      {"B", {{3.0, 4.0}, {5.0, 3.0}, {8.0, 1.0}, {2.5, 7.5}}},  // any order
  };
  const FrontComparison c = compare_fronts(fronts);
  EXPECT_EQ(c.fronts, 2u);
  EXPECT_DOUBLE_EQ(c.lo, 2.5);
  EXPECT_DOUBLE_EQ(c.hi, 6.0);
  EXPECT_EQ(c.alone, "A");
  EXPECT_DOUBLE_EQ(c.alone_from, 1.0);
  // x in [2.5, 6]: 2.5, 3, 4, 5, 6 -> positions 1, 2, 3 of 0..4.
  ASSERT_EQ(c.leads.size(), 3u);
  EXPECT_DOUBLE_EQ(c.leads[0].level, 3.0);
  EXPECT_EQ(c.leads[0].leader, "B");
  EXPECT_DOUBLE_EQ(c.leads[0].leader_y, 4.0);
  EXPECT_EQ(c.leads[0].runner_up, "A");
  EXPECT_DOUBLE_EQ(c.leads[0].runner_up_y, 8.0);
  EXPECT_DOUBLE_EQ(c.leads[0].margin(), 4.0);
  EXPECT_EQ(c.leads[0].reaching, 2u);
  EXPECT_DOUBLE_EQ(c.leads[1].level, 4.0);
  EXPECT_EQ(c.leads[1].leader, "B");
  EXPECT_DOUBLE_EQ(c.leads[1].margin(), 2.0);  // A 6 against B 4
  EXPECT_DOUBLE_EQ(c.leads[2].level, 5.0);
  EXPECT_DOUBLE_EQ(c.leads[2].leader_y, 3.0);
  EXPECT_DOUBLE_EQ(c.leads[2].runner_up_y, 6.0);
}

TEST(CompareFronts, InterpolatesBetweenTheSortedValuesAndKeepsEqualLevelsOnce) {
  // Overlap [0, 1]; values 0, 0, 1, 1 -> positions 0.75, 1.5, 2.25: 0, 0.5, 1.
  const std::vector<NamedFront> fronts = {{"A", {{0.0, 3.0}, {1.0, 1.0}}}, {"B", {{0.0, 2.0}, {1.0, 1.5}}}};
  const FrontComparison c = compare_fronts(fronts);
  ASSERT_EQ(c.leads.size(), 3u);
  EXPECT_DOUBLE_EQ(c.leads[0].level, 0.0);
  EXPECT_EQ(c.leads[0].leader, "B");   // 2 against 3
  EXPECT_DOUBLE_EQ(c.leads[1].level, 0.5);
  EXPECT_EQ(c.leads[1].leader, "B");   // still only the x = 0 points reach
  EXPECT_DOUBLE_EQ(c.leads[2].level, 1.0);
  EXPECT_EQ(c.leads[2].leader, "A");   // 1 against 1.5
  EXPECT_TRUE(c.alone.empty());        // both start at 0

  const double one[] = {50.0, 50.0};
  const FrontComparison same = compare_fronts(fronts, one);
  EXPECT_EQ(same.leads.size(), 1u);
}

TEST(CompareFronts, TiesGoToTheFrontListedFirst) {
  const std::vector<NamedFront> fronts = {{"first", {{1.0, 2.0}}}, {"second", {{1.0, 2.0}}}};
  const FrontComparison c = compare_fronts(fronts);
  ASSERT_EQ(c.leads.size(), 1u);
  EXPECT_EQ(c.leads[0].leader, "first");
  EXPECT_EQ(c.leads[0].runner_up, "second");
  EXPECT_DOUBLE_EQ(c.leads[0].margin(), 0.0);
}

TEST(CompareFronts, ComparesAtTheOverlapsStartWhenTheRangesBarelyMeet) {
  // A spans [1, 2], B [3, 4]: hi = 2 < lo = 3, no point in between: the one level 3, where A
  // offers its cheapest point and B its first.
  const std::vector<NamedFront> fronts = {{"A", {{1.0, 5.0}, {2.0, 4.0}}}, {"B", {{3.0, 1.0}, {4.0, 0.5}}}};
  const FrontComparison c = compare_fronts(fronts);
  ASSERT_EQ(c.leads.size(), 1u);
  EXPECT_DOUBLE_EQ(c.leads[0].level, 3.0);
  EXPECT_EQ(c.leads[0].leader, "B");
  EXPECT_DOUBLE_EQ(c.leads[0].margin(), 3.0);
  EXPECT_EQ(c.alone, "A");
}

TEST(CompareFronts, LeavesEmptyFrontsOutAndNeedsTwo) {
  const std::vector<NamedFront> fronts = {{"A", {}}, {"B", {{1.0, 1.0}}}, {"C", {}}};
  const FrontComparison c = compare_fronts(fronts);
  EXPECT_EQ(c.fronts, 1u);
  EXPECT_TRUE(c.leads.empty());
  EXPECT_TRUE(c.alone.empty());

  // Of three fronts, the runner-up is the second lowest, whoever reaches.
  const std::vector<NamedFront> three = {
      {"A", {{1.0, 3.0}}}, {"B", {}}, {"C", {{1.0, 1.0}}}, {"D", {{1.0, 2.0}}}};
  const FrontComparison t = compare_fronts(three);
  EXPECT_EQ(t.fronts, 3u);
  ASSERT_EQ(t.leads.size(), 1u);
  EXPECT_EQ(t.leads[0].leader, "C");
  EXPECT_EQ(t.leads[0].runner_up, "D");
  EXPECT_EQ(t.leads[0].reaching, 3u);
}

TEST(CompareFronts, RefusesPercentilesOutsideTheRangeAndNonFinitePoints) {
  const std::vector<NamedFront> fronts = {{"A", {{1.0, 1.0}}}, {"B", {{1.0, 2.0}}}};
  const double bad[] = {101.0};
  EXPECT_THROW((void)compare_fronts(fronts, bad), std::invalid_argument);
  const std::vector<NamedFront> nan = {{"A", {{1.0, std::nan("")}}}, {"B", {{1.0, 2.0}}}};
  EXPECT_THROW((void)compare_fronts(nan), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
