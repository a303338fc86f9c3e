#include "tuner/benchmark/mo_test_functions.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "core/types.hpp"
#include "tuner/pareto/hypervolume.hpp"

namespace quadtune {
namespace {

TEST(MoTestProblems, HaveTheirNamesAndSizes) {
  for (const std::string& name : mo_test_problem_names()) {
    const MoTestProblem p = make_mo_test_problem(name);
    EXPECT_EQ(p.name, name);
    EXPECT_EQ(p.evaluate(Eigen::VectorXd::Constant(p.dim, 0.3)).objectives.size(),
              static_cast<std::size_t>(p.objectives));
  }
  EXPECT_EQ(zdt1().dim, 30);
  EXPECT_EQ(dtlz2().dim, 12);
  EXPECT_EQ(dtlz2().objectives, 3);
  EXPECT_EQ(dtlz2(7, 4).objectives, 4);
  EXPECT_THROW((void)dtlz2(2, 3), std::invalid_argument);
  EXPECT_THROW((void)zdt1(1), std::invalid_argument);
  try {
    (void)make_mo_test_problem("zdt4");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "multi-objective test problem \"zdt4\": unknown; expected zdt1, zdt2, zdt3, dtlz2, constr");
  }
}

TEST(MoTestProblems, ZdtFrontIsWhereTheTailIsZero) {
  for (const MoTestProblem& p : {zdt1(), zdt2(), zdt3()}) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(p.dim);
    x[0] = 0.25;
    const PointScore s = p.evaluate(x);
    EXPECT_TRUE(s.feasible());
    EXPECT_DOUBLE_EQ(s.objectives[0], 0.25);
    const double want = p.name == "zdt1" ? 0.5 : p.name == "zdt2" ? 0.9375 : 0.5 - 0.25 * std::sin(2.5 * kPi);
    EXPECT_NEAR(s.objectives[1], want, 1e-15) << p.name;
    // Any other tail is worse in f2 at the same f1.
    x[5] = 0.5;
    EXPECT_GT(p.evaluate(x).objectives[1], s.objectives[1]);
  }
}

TEST(MoTestProblems, SampledFrontsHaveTheKnownHypervolumes) {
  const std::vector<double> ref{1.1, 1.1};
  // Closed forms against (1.1, 1.1): integral_0^1 (1.1 - f2(f1)) df1 plus the strip
  // f1 in [1, 1.1], 0.1 x 1.1.
  const double zdt1_hv = (1.1 - 1.0 + 2.0 / 3.0) + 0.11;  // int (0.1 + sqrt x) = 0.1 + 2/3
  const double zdt2_hv = (1.1 - 1.0 + 1.0 / 3.0) + 0.11;  // int (0.1 + x^2) = 0.1 + 1/3
  EXPECT_NEAR(hypervolume(zdt1().sample_front(10000), ref), zdt1_hv, 1e-4);
  EXPECT_NEAR(hypervolume(zdt2().sample_front(10000), ref), zdt2_hv, 1e-4);
  // zdt3: 1.331762, the non-dominated part of its curve on a grid of 2e6 + 1 values of f1
  // (computed apart, in Python); 10,000 samples come within 1e-4 of it, from below.
  const double zdt3_sampled = hypervolume(zdt3().sample_front(10000), ref);
  EXPECT_LT(zdt3_sampled, 1.331763);
  EXPECT_GT(zdt3_sampled, 1.331762 - 2e-4);
  // dtlz2: the box less an eighth of the unit ball, 1.331 - pi / 6, approached from below.
  const double dtlz2_hv = 1.331 - kPi / 6.0;
  const double sampled = hypervolume(dtlz2().sample_front(10000), std::vector<double>{1.1, 1.1, 1.1});
  EXPECT_LT(sampled, dtlz2_hv);
  EXPECT_GT(sampled, dtlz2_hv - 0.01);
}

TEST(MoTestProblems, SampledFrontsAreWhatTheProblemsReach) {
  // dtlz2 at g = 0: on the unit sphere.
  const MoTestProblem d = dtlz2();
  Rng rng(3);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd x = Eigen::VectorXd::Constant(d.dim, 0.5);
    x[0] = rng.uniform();
    x[1] = rng.uniform();
    double r2 = 0.0;
    for (double f : d.evaluate(x).objectives) r2 += f * f;
    EXPECT_NEAR(r2, 1.0, 1e-12);
  }
  for (const auto& f : d.sample_front(100)) EXPECT_NEAR(f[0] * f[0] + f[1] * f[1] + f[2] * f[2], 1.0, 1e-12);
  EXPECT_EQ(d.sample_front(100).size(), 91u);  // the lattice of 12 divisions: C(14, 2)
  EXPECT_EQ(d.sample_front(1).size(), 3u);     // at least the unit vectors
  EXPECT_EQ(zdt1().sample_front(500).size(), 500u);
}

TEST(MoTestProblems, ConstrIsConstrainedAndItsFrontFeasible) {
  const MoTestProblem c = constr();
  // u = (0, 0): x = (0.1, 0): c1 = -5.1, c2 = -0.1.
  const PointScore s = c.evaluate(Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(s.violation, 5.2, 1e-12);
  EXPECT_FALSE(s.feasible());
  // The front's points, mapped back to the cube, are feasible and score themselves.
  for (const auto& f : c.sample_front(50)) {
    const double x1 = f[0];
    const double x2 = f[0] <= 2.0 / 3.0 ? 6.0 - 9.0 * x1 : 0.0;
    const PointScore p = c.evaluate(Eigen::Vector2d((x1 - 0.1) / 0.9, x2 / 5.0));
    EXPECT_LE(p.violation, 1e-12);
    EXPECT_NEAR(p.objectives[0], f[0], 1e-12);
    EXPECT_NEAR(p.objectives[1], f[1], 1e-9);
  }
  // A ScoreObjective writes every point of the batch.
  std::vector<PointScore> out(2);
  c.objective()({Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.0)}, out);
  EXPECT_TRUE(out[0].feasible());
  EXPECT_DOUBLE_EQ(out[0].objectives[1], 1.0);
  EXPECT_FALSE(out[1].feasible());
}

}  // namespace
}  // namespace quadtune
