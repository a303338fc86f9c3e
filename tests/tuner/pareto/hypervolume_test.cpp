#include "tuner/pareto/hypervolume.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

using Points = std::vector<std::vector<double>>;

double hv(const Points& p, const std::vector<double>& r) { return hypervolume(p, r); }

/// Inclusion-exclusion over every non-empty subset: the measure of a union of boxes
/// [p, r) is sum_S (-1)^(|S|+1) prod_k (r_k - max_{i in S} p_ik). Independent of the sweeps,
/// exponential in n: for at most a dozen points.
double brute_force(const Points& pts, const std::vector<double>& r) {
  Points in;
  for (const auto& p : pts) {
    bool strictly = true;
    for (std::size_t k = 0; k < r.size(); ++k) strictly = strictly && p[k] < r[k];
    if (strictly) in.push_back(p);
  }
  double total = 0.0;
  const std::size_t n = in.size();
  for (unsigned long mask = 1; mask < (1ul << n); ++mask) {
    double vol = 1.0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      double hi = -std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i)
        if (mask & (1ul << i)) hi = std::max(hi, in[i][k]);
      vol *= r[k] - hi;
    }
    total += (__builtin_popcountl(mask) % 2 == 1) ? vol : -vol;
  }
  return total;
}

TEST(Hypervolume, OnePointIsItsBox) {
  EXPECT_DOUBLE_EQ(hv({{1, 2}}, {3, 5}), 6.0);
  EXPECT_DOUBLE_EQ(hv({{1, 2, 3}}, {2, 4, 7}), 8.0);
  EXPECT_DOUBLE_EQ(hv({{1, 2, 3, 4}}, {2, 4, 7, 5}), 8.0);
  EXPECT_DOUBLE_EQ(hv({{0.5}, {0.25}}, {1}), 0.75);
  EXPECT_DOUBLE_EQ(hv({}, {1, 1}), 0.0);
}

TEST(Hypervolume, TwoDimensionsByHand) {
  // Staircase (1, 3), (2, 2), (3, 1) against (4, 4): columns of width 1 and heights 1, 2, 3.
  EXPECT_DOUBLE_EQ(hv({{1, 3}, {2, 2}, {3, 1}}, {4, 4}), 6.0);
  // Any order, a dominated point (3, 3) and a duplicate add nothing.
  EXPECT_DOUBLE_EQ(hv({{3, 1}, {3, 3}, {1, 3}, {2, 2}, {2, 2}}, {4, 4}), 6.0);
  // Equal first objectives: only the lower second counts.
  EXPECT_DOUBLE_EQ(hv({{1, 3}, {1, 2}}, {4, 4}), 6.0);
}

TEST(Hypervolume, ThreeDimensionsByHand) {
  // (0,0,2), (0,2,0), (2,0,0) against (3,3,3): each box 3*3*1 = 9... boxes [p, r):
  // A = [0,3)x[0,3)x[2,3): 9; B = [0,3)x[2,3)x[0,3): 9; C = [2,3)x[0,3)x[0,3): 9;
  // pairwise overlaps 3 each, the triple 1: 27 - 9 + 1 = 19.
  EXPECT_DOUBLE_EQ(hv({{0, 0, 2}, {0, 2, 0}, {2, 0, 0}}, {3, 3, 3}), 19.0);
  // A dominated point, a duplicate, and points on or beyond the reference change nothing.
  EXPECT_DOUBLE_EQ(hv({{0, 0, 2}, {1, 1, 2}, {0, 2, 0}, {2, 0, 0}, {2, 0, 0}, {0, 0, 3}, {-1, -1, 5}},
                      {3, 3, 3}),
                   19.0);
  // The staircase must drop a stair when a later point dominates it in (x, y): boxes of 2
  // and 4 overlapping in 1.
  EXPECT_DOUBLE_EQ(hv({{1, 1, 0}, {0, 0, 1}}, {2, 2, 2}), 5.0);
}

TEST(Hypervolume, PointsNotStrictlyInsideTheReferenceAreIgnored) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(hv({{4, 0}, {0, 4}, {5, 5}, {nan, 1}}, {4, 4}), 0.0);
  EXPECT_DOUBLE_EQ(hv({{4, 0}, {1, 1}}, {4, 4}), 9.0);
}

TEST(Hypervolume, RefusesMismatchedSizes) {
  EXPECT_THROW((void)hv({{1, 2}}, {}), std::invalid_argument);
  try {
    (void)hv({{1, 2}, {1, 2, 3}}, {4, 4});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "hypervolume: point 1 has 3 objectives, the reference point 2");
  }
}

Points random_points(Rng& rng, std::size_t n, std::size_t m, bool on_grid) {
  Points p(n, std::vector<double>(m));
  for (auto& x : p)
    for (double& v : x) v = on_grid ? static_cast<double>(rng.below(5)) / 4.0 : rng.uniform();
  return p;
}

TEST(Hypervolume, MatchesInclusionExclusionOnRandomSets) {
  Rng rng(2028);
  for (std::size_t m : {2u, 3u, 4u, 5u}) {
    const std::vector<double> ref(m, 1.1);
    for (int trial = 0; trial < 40; ++trial) {
      // Every other set on a coarse grid: ties and duplicates in every coordinate.
      const std::size_t n = 1 + rng.below(10);
      const Points p = random_points(rng, n, m, trial % 2 == 1);
      const double want = brute_force(p, ref);
      EXPECT_NEAR(hv(p, ref), want, 1e-12 * std::max(1.0, want)) << "m = " << m << ", trial " << trial;
    }
  }
}

TEST(Hypervolume, ThreeDimensionsMatchesTheSlicingRecursionOnLargerSets) {
  // The m = 3 sweep against slicing over the third objective with the 2-D sweep in each slice.
  Rng rng(7);
  const Points p = random_points(rng, 300, 3, false);
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a][2] < p[b][2]; });
  double want = 0.0;
  Points below;
  for (std::size_t i = 0; i < order.size(); ++i) {
    below.push_back({p[order[i]][0], p[order[i]][1]});
    const double next = i + 1 < order.size() ? p[order[i + 1]][2] : 1.0;
    want += hv(below, {1.0, 1.0}) * (next - p[order[i]][2]);
  }
  EXPECT_NEAR(hv(p, {1.0, 1.0, 1.0}), want, 1e-12);
}

}  // namespace
}  // namespace quadtune
