// Which runs share the SIMD lanes (tuner/evaluation/lane_groups.hpp): the grouping rules the
// tuning back-end and the held-out validation both follow.
#include <gtest/gtest.h>

#include <numeric>

#include "core/simd/lane_batch.hpp"
#include "tuner/evaluation/lane_groups.hpp"

namespace quadtune {
namespace {

using Indices = std::vector<std::size_t>;

// The grouping compares setups by address only; these stand in for two setups.
const int kSetupObjects[2] = {0, 0};
const SimSetup* const A = reinterpret_cast<const SimSetup*>(&kSetupObjects[0]);
const SimSetup* const B = reinterpret_cast<const SimSetup*>(&kSetupObjects[1]);
constexpr auto kWidth = static_cast<std::size_t>(kLaneWidth);

LaneKey lane(const SimSetup* s, ControllerKind k = ControllerKind::PC) { return {s, k, true}; }
LaneKey scalar(const SimSetup* s) { return {s, ControllerKind::PC, false}; }

Indices range(std::size_t from, std::size_t to) {
  Indices v(to - from);
  std::iota(v.begin(), v.end(), from);
  return v;
}

TEST(LaneGroups, RunsOfOneSetupAndKindShareATaskInIndexOrder) {
  const std::vector<LaneKey> keys = {lane(A), lane(B), lane(A), lane(B), lane(A)};
  const LaneGroups g = group_for_lanes(keys);
  EXPECT_EQ(g.tasks, (std::vector<Indices>{{0, 2, 4}, {1, 3}}));
  EXPECT_TRUE(g.alone.empty());
}

TEST(LaneGroups, OneSetupWithTwoControllerKindsMakesTwoGroups) {
  const std::vector<LaneKey> keys = {lane(A, ControllerKind::PC), lane(A, ControllerKind::WC),
                                     lane(A, ControllerKind::PC), lane(A, ControllerKind::WC)};
  EXPECT_EQ(group_for_lanes(keys).tasks, (std::vector<Indices>{{0, 2}, {1, 3}}));
}

TEST(LaneGroups, AFullTaskIsFollowedByANewOneOfTheSameGroup) {
  // 2 x kLaneWidth + 3 runs of one setup: two full tasks, then the rest in a third.
  const std::vector<LaneKey> keys(2 * kWidth + 3, lane(A));
  const LaneGroups g = group_for_lanes(keys);
  EXPECT_EQ(g.tasks, (std::vector<Indices>{range(0, kWidth), range(kWidth, 2 * kWidth),
                                           range(2 * kWidth, 2 * kWidth + 3)}));
  EXPECT_TRUE(g.alone.empty());
}

TEST(LaneGroups, TasksComeInTheOrderOfTheirFirstRun) {
  // A fills its first task, B opens one, then A's ninth run opens A's second task.
  std::vector<LaneKey> keys(kWidth, lane(A));
  keys.push_back(lane(B));
  keys.push_back(lane(A));
  keys.push_back(lane(B));
  keys.push_back(lane(A));
  const LaneGroups g = group_for_lanes(keys);
  ASSERT_EQ(g.tasks.size(), 3u);
  EXPECT_EQ(g.tasks[0], range(0, kWidth));
  EXPECT_EQ(g.tasks[1], (Indices{kWidth, kWidth + 2}));
  EXPECT_EQ(g.tasks[2], (Indices{kWidth + 1, kWidth + 3}));
}

TEST(LaneGroups, AGroupOfOneRunsAlone) {
  // One run in lanes costs more than its scalar run; so does a last task left with one run.
  const std::vector<LaneKey> keys = {lane(A), lane(B), lane(B)};
  const LaneGroups g = group_for_lanes(keys);
  EXPECT_EQ(g.tasks, (std::vector<Indices>{{1, 2}}));
  EXPECT_EQ(g.alone, (Indices{0}));

  const std::vector<LaneKey> nine(kWidth + 1, lane(A));
  const LaneGroups h = group_for_lanes(nine);
  EXPECT_EQ(h.tasks, (std::vector<Indices>{range(0, kWidth)}));
  EXPECT_EQ(h.alone, (Indices{kWidth}));
}

TEST(LaneGroups, RunsThatMayNotUseTheLanesRunAloneAndSplitNoGroup) {
  const std::vector<LaneKey> keys = {lane(A), scalar(A), lane(A), scalar(B), lane(B)};
  const LaneGroups g = group_for_lanes(keys);
  EXPECT_EQ(g.tasks, (std::vector<Indices>{{0, 2}}));
  // Ascending: the refused runs and the lone run of B together.
  EXPECT_EQ(g.alone, (Indices{1, 3, 4}));
}

TEST(LaneGroups, EveryRunIsInExactlyOnePlace) {
  std::vector<LaneKey> keys;
  for (std::size_t i = 0; i < 50; ++i)
    keys.push_back(i % 7 == 3 ? scalar(A) : lane(i % 3 == 0 ? B : A, i % 2 ? ControllerKind::PC : ControllerKind::MC));
  const LaneGroups g = group_for_lanes(keys);
  std::vector<int> seen(keys.size(), 0);
  for (const Indices& t : g.tasks) {
    EXPECT_GE(t.size(), 2u);
    EXPECT_LE(t.size(), kWidth);
    EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
    for (std::size_t i : t) {
      ++seen[i];
      EXPECT_EQ(keys[i].setup, keys[t[0]].setup);
      EXPECT_EQ(keys[i].kind, keys[t[0]].kind);
      EXPECT_TRUE(keys[i].lanes);
    }
  }
  for (std::size_t i = 1; i < g.tasks.size(); ++i) EXPECT_LT(g.tasks[i - 1][0], g.tasks[i][0]);
  EXPECT_TRUE(std::is_sorted(g.alone.begin(), g.alone.end()));
  for (std::size_t i : g.alone) ++seen[i];
  EXPECT_EQ(seen, std::vector<int>(keys.size(), 1));
}

TEST(LaneGroups, NothingToGroupGivesNothing) {
  const LaneGroups g = group_for_lanes({});
  EXPECT_TRUE(g.tasks.empty());
  EXPECT_TRUE(g.alone.empty());
}

}  // namespace
}  // namespace quadtune
