#include "tuner/optimizers/search_space.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

TEST(SearchSpace, AroundGivesTenfoldLogBoundsByDefault) {
  const SearchSpace s = SearchSpace::around({"kp_x", "kd_x"}, vec({2.0, 0.5}));
  ASSERT_FALSE(s.validate());
  EXPECT_DOUBLE_EQ(s.lower[0], 0.2);
  EXPECT_DOUBLE_EQ(s.upper[0], 20.0);
  EXPECT_DOUBLE_EQ(s.lower[1], 0.05);
  EXPECT_DOUBLE_EQ(s.upper[1], 5.0);
  EXPECT_EQ(s.scales[0], Scale::Log);
  EXPECT_EQ(s.dim(), 2);
}

TEST(SearchSpace, LogMapPutsTheBaseValueAtTheCentreAndHitsTheBoundsExactly) {
  const SearchSpace s = SearchSpace::around({"a", "b"}, vec({2.0, 0.5}));
  const Eigen::VectorXd mid = s.to_params(vec({0.5, 0.5}));
  EXPECT_NEAR(mid[0], 2.0, 1e-12);
  EXPECT_NEAR(mid[1], 0.5, 1e-12);
  const Eigen::VectorXd lo = s.to_params(vec({0.0, 1.0}));
  EXPECT_EQ(lo[0], s.lower[0]);
  EXPECT_EQ(lo[1], s.upper[1]);
  // Equal unit steps are equal factors: 0.25 is a factor sqrt(10) below the base.
  EXPECT_NEAR(s.to_params(vec({0.25, 0.75}))[0], 2.0 / std::sqrt(10.0), 1e-12);
}

TEST(SearchSpace, LinearMapIsAffine) {
  SearchSpace s = SearchSpace::around({"a"}, vec({-2.0}), 10.0, /*log=*/false);
  ASSERT_FALSE(s.validate());
  EXPECT_DOUBLE_EQ(s.lower[0], -20.0);
  EXPECT_DOUBLE_EQ(s.upper[0], -0.2);
  EXPECT_NEAR(s.to_params(vec({0.5}))[0], -10.1, 1e-12);
}

TEST(SearchSpace, ToUnitInvertsToParams) {
  SearchSpace s = SearchSpace::around({"a", "b", "c"}, vec({3.0, 0.01, 40.0}));
  s.scales[1] = Scale::Linear;
  const Eigen::VectorXd u = vec({0.1, 0.7, 0.93});
  EXPECT_LT((s.to_unit(s.to_params(u)) - u).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SearchSpace, ValidateNamesTheDimensionAndTheViolatedBound) {
  SearchSpace s;
  s.names = {"kp_x", "kd_x"};
  s.lower = vec({3.0, 1.0});
  s.upper = vec({2.0, 4.0});
  s.scales = {Scale::Linear, Scale::Linear};
  EXPECT_EQ(s.validate().value_or(""), "bounds.kp_x: lower 3 > upper 2");

  s.lower[0] = 2.0;
  EXPECT_EQ(s.validate().value_or(""),
            "bounds.kp_x: lower 2 = upper 2: the interval is empty (leave the gain out of the "
            "search instead)");

  s.upper[0] = 5.0;
  s.lower[1] = 0.0;
  s.scales[1] = Scale::Log;
  EXPECT_EQ(s.validate().value_or(""),
            "bounds.kd_x: lower 0 on a log scale: must be > 0 (use a linear scale for signed gains)");

  s.lower[1] = 1.0;
  s.names[1] = "kp_x";
  EXPECT_EQ(s.validate().value_or(""), "bounds.kp_x: the name appears more than once");

  s.names[1] = "kd_x";
  EXPECT_FALSE(s.validate());
  s.scales.pop_back();
  EXPECT_EQ(s.validate().value_or(""),
            "bounds: 2 names, 2 lower bounds, 2 upper bounds, 1 scales: the sizes must agree");
}

TEST(SearchSpace, LogSpaceAroundANegativeGainIsInvalid) {
  const SearchSpace s = SearchSpace::around({"k"}, vec({-1.0}));
  EXPECT_EQ(s.validate().value_or(""),
            "bounds.k: lower -10 on a log scale: must be > 0 (use a linear scale for signed gains)");
}

TEST(SearchSpace, AroundRejectsAFactorNotAboveOne) {
  try {
    (void)SearchSpace::around({"k"}, vec({1.0}), 1.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SearchSpace::around: factor = 1: must be finite and > 1");
  }
  EXPECT_THROW((void)SearchSpace::around({"k", "j"}, vec({1.0})), std::invalid_argument);
}

}  // namespace
}  // namespace quadtune
