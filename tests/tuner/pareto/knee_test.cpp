#include "tuner/pareto/knee.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

using Points = std::vector<std::vector<double>>;

TEST(KneePoint, IsThePointFarthestBelowTheChordIn2D) {
  // Extremes (0, 10) and (10, 0); (3, 3) lies 4 / sqrt(2) below the chord, (1, 6) 3 / sqrt(2).
  const Points f{{0, 10}, {1, 6}, {3, 3}, {6, 1.5}, {10, 0}};
  EXPECT_EQ(knee_point(f), 2u);
}

TEST(KneePoint, DoesNotDependOnTheObjectivesUnits) {
  Points f{{0, 10}, {1, 6}, {3, 3}, {6, 1.5}, {10, 0}};
  for (auto& p : f) {
    p[0] = 1000.0 * p[0] + 7.0;  // watts against metres, and an offset
    p[1] = 0.001 * p[1] - 3.0;
  }
  EXPECT_EQ(knee_point(f), 2u);
}

TEST(KneePoint, OnTheConvexZdt1FrontIsWhereTheSlopeIsMinusOne) {
  // f2 = 1 - sqrt(f1) on [0, 1] (already normalised): f1 + f2 is smallest at f1 = 1/4.
  Points f;
  for (int i = 0; i <= 100; ++i) f.push_back({i / 100.0, 1.0 - std::sqrt(i / 100.0)});
  EXPECT_EQ(knee_point(f), 25u);
}

TEST(KneePoint, ThreeObjectives) {
  // A convex front: the bulge towards the ideal point is the knee.
  const Points convex{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2, 0.2, 0.2}, {0.5, 0.5, 0}, {0.1, 0.3, 0.15}};
  EXPECT_EQ(knee_point(convex), 5u);
  // A concave one (the sphere's octant, DTLZ2): every point lies above the plane through
  // the extremes, so an extreme is the knee, the first of them.
  const double c = 1.0 / std::sqrt(3.0);
  EXPECT_EQ(knee_point(Points{{c, c, c}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}), 1u);
}

TEST(KneePoint, TiesGoToTheLowestIndexAndConstantObjectivesCountZero) {
  // A straight front: every point on the chord.
  EXPECT_EQ(knee_point(Points{{0, 2}, {1, 1}, {2, 0}}), 0u);
  EXPECT_EQ(knee_point(Points{{1, 1}, {0, 2}, {2, 0}}), 0u);
  // Objective 1 constant: only objective 0 decides.
  EXPECT_EQ(knee_point(Points{{3, 5}, {1, 5}, {2, 5}}), 1u);
  EXPECT_EQ(knee_point(Points{{4, 4}}), 0u);
}

TEST(KneePoint, RefusesBadFronts) {
  EXPECT_THROW((void)knee_point(Points{}), std::invalid_argument);
  EXPECT_THROW((void)knee_point(Points{{1, 2}, {1}}), std::invalid_argument);
  try {
    (void)knee_point(Points{{1, 2}, {0, std::numeric_limits<double>::quiet_NaN()}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "knee_point: point 1 objective 1 = nan: must be finite");
  }
}

}  // namespace
}  // namespace quadtune
