// Drawing an uncertainty set's scenarios (docs/robust.md#sampling): stratified marginals,
// determinism from the seed, and draws that do not move when a parameter is added.
#include "tuner/robust/parameter_draw.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

Distribution mass() {
  DistributionOptions o;
  o.key = "uncertainty.mass";
  o.nominal = 0.285;
  o.fraction = 0.2;
  o.positive = true;
  return Distribution(o);
}

Distribution inertia_list() {
  DistributionOptions o;
  o.kind = DistributionKind::List;
  o.nominal = 5.136e-3;
  o.values = {0.8, 1.0, 1.2, 1.4};
  return Distribution(o);
}

Distribution drag_normal() {
  DistributionOptions o;
  o.kind = DistributionKind::Normal;
  o.nominal = 0.13;
  o.sd = 0.1;
  return Distribution(o);
}

TEST(ParameterDraw, MarginalsAreStratified) {
  const std::vector<Distribution> ps = {mass(), inertia_list(), drag_normal()};
  const auto draws = draw_parameters(ps, 8, 2026);
  ASSERT_EQ(draws.size(), 8u);
  // Uniform mass: one draw in each eighth of [0.8, 1.2] x nominal.
  std::vector<int> hits(8, 0);
  for (const auto& row : draws) {
    ASSERT_EQ(row.size(), 3u);
    const double u = (row[0] - ps[0].lower()) / (ps[0].upper() - ps[0].lower());
    ++hits[std::min<std::size_t>(7, static_cast<std::size_t>(u * 8.0))];
    EXPECT_GE(row[2], ps[2].lower());
    EXPECT_LE(row[2], ps[2].upper());
  }
  for (int h : hits) EXPECT_EQ(h, 1);
  // A list of 4 values with 8 draws: each value exactly twice.
  for (double f : {0.8, 1.0, 1.2, 1.4}) {
    const auto n = std::count_if(draws.begin(), draws.end(),
                                 [&](const auto& row) { return row[1] == 5.136e-3 * f; });
    EXPECT_EQ(n, 2) << "value " << f;
  }
}

TEST(ParameterDraw, DeterministicAndStableUnderAddedParameters) {
  const std::vector<Distribution> two = {mass(), drag_normal()};
  const std::vector<Distribution> three = {mass(), drag_normal(), inertia_list()};
  const auto a = draw_parameters(two, 16, 7);
  EXPECT_EQ(a, draw_parameters(two, 16, 7));
  EXPECT_NE(a, draw_parameters(two, 16, 8));
  const auto b = draw_parameters(three, 16, 7);
  for (std::size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(b[i][0], a[i][0]);
    EXPECT_EQ(b[i][1], a[i][1]);
  }
}

TEST(ParameterDraw, GivenColumnsAreTheDesignsColumnsWhateverTheOthers) {
  const std::vector<Distribution> three = {mass(), drag_normal(), inertia_list()};
  const std::uint64_t in_order[] = {0, 1, 2};
  EXPECT_EQ(draw_parameters(three, in_order, 16, 7), draw_parameters(three, 16, 7));
  // Parameter 2 on a column of its own: the same values with or without the others.
  const std::uint64_t own[] = {0, 1, 1021};
  const std::uint64_t own_alone[] = {1021};
  const auto a = draw_parameters(three, own, 16, 7);
  const auto b = draw_parameters(std::vector<Distribution>{inertia_list()}, own_alone, 16, 7);
  for (std::size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(a[i][0], draw_parameters(three, 16, 7)[i][0]);
    EXPECT_EQ(a[i][2], b[i][0]);
  }
  const std::uint64_t twice[] = {4, 4};
  EXPECT_THROW((void)draw_parameters(std::vector<Distribution>{mass(), mass()}, twice, 4, 1),
               std::invalid_argument);
}

TEST(ParameterDraw, EdgeCases) {
  EXPECT_THROW((void)draw_parameters(std::vector<Distribution>{mass()}, 0, 1),
               std::invalid_argument);
  const auto empty = draw_parameters({}, 3, 1);
  ASSERT_EQ(empty.size(), 3u);
  EXPECT_TRUE(empty[0].empty());
}

}  // namespace
}  // namespace quadtune
