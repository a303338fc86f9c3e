// Integrators of docs/model.md#7-integrators against closed-form solutions: orders of convergence
// of the fixed-step methods, tolerance and landing of the adaptive one.
#include <cmath>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "core/integrators/bs3.hpp"
#include "core/integrators/dp45.hpp"
#include "core/integrators/rk4.hpp"
#include "core/types.hpp"
// Heap allocations are counted (counting_allocator.hpp) to show the hot paths make none.
#include "counting_allocator.hpp"

namespace quadtune {
namespace {

using V2 = StateVec<2>;

/// x0' = -2 t x0, x1' = cos t: non-autonomous, so wrong stage times show up.
/// Solution from (1, 0): x0 = exp(-t^2), x1 = sin t.
struct Gaussian {
  V2 operator()(double t, const V2& x) const { return V2(-2.0 * t * x[0], std::cos(t)); }
  static V2 exact(double t) { return V2(std::exp(-t * t), std::sin(t)); }
};

/// x' = A x, A = [[0, 1], [-1, 0]]: x = (cos t, -sin t) from (1, 0).
struct Rotation {
  V2 operator()(double, const V2& x) const { return V2(x[1], -x[0]); }
  static V2 exact(double t) { return V2(std::cos(t), -std::sin(t)); }
};

template <class Ode, class Step>
double global_error(Step step, double T, int n) {
  const Ode f;
  const double h = T / n;
  V2 x = Ode::exact(0.0);
  for (int k = 0; k < n; ++k) x = step(f, k * h, h, x);
  return (x - Ode::exact(T)).norm();
}

struct Bs3 {
  template <class F> V2 operator()(const F& f, double t, double h, const V2& x) const {
    return bs3_step(f, t, h, x);
  }
};
struct Rk4 {
  template <class F> V2 operator()(const F& f, double t, double h, const V2& x) const {
    return rk4_step(f, t, h, x);
  }
};

template <class Ode, class Step>
void expect_order(double T, int n, double lo, double hi) {
  for (int refine = 0; refine < 3; ++refine) {
    const double e1 = global_error<Ode>(Step{}, T, n << refine);
    const double e2 = global_error<Ode>(Step{}, T, n << (refine + 1));
    EXPECT_GE(e1 / e2, lo) << "n = " << (n << refine) << ", errors " << e1 << ", " << e2;
    EXPECT_LE(e1 / e2, hi) << "n = " << (n << refine) << ", errors " << e1 << ", " << e2;
  }
}

TEST(Bs3, IsThirdOrder) {
  expect_order<Rotation, Bs3>(2.0, 20, 7.0, 9.0);
  // The Gaussian reaches the asymptotic regime later (ratio 10 at n = 10, 8.5 at n = 40).
  expect_order<Gaussian, Bs3>(2.0, 40, 7.0, 9.0);
}

TEST(Rk4, IsFourthOrder) {
  expect_order<Rotation, Rk4>(2.0, 10, 14.0, 18.0);
  expect_order<Gaussian, Rk4>(2.0, 40, 14.0, 18.0);
}

TEST(Bs3, EvaluatesStagesAtItsNodes) {
  double times[3] = {0, 0, 0};
  int calls = 0;
  auto f = [&](double t, const V2& x) -> V2 {
    times[calls++] = t;
    return x;
  };
  (void)bs3_step(f, 1.0, 0.1, V2(1.0, 2.0));
  ASSERT_EQ(calls, 3);
  EXPECT_EQ(times[0], 1.0);
  EXPECT_EQ(times[1], 1.0 + 0.05);
  EXPECT_EQ(times[2], 1.0 + 0.075);
}

TEST(Bs3, SuppliedFirstStageGivesBitIdenticalStep) {
  const Gaussian f;
  const V2 x(0.7, -0.3);
  const double t = 0.37, h = 1e-3;
  const V2 k1 = f(t, x);
  const V2 plain = bs3_step(f, t, h, x);
  const V2 supplied = bs3_step(f, t, h, x, k1);
  EXPECT_EQ(plain[0], supplied[0]);
  EXPECT_EQ(plain[1], supplied[1]);
}

TEST(Rk4, SuppliedFirstStageGivesBitIdenticalStep) {
  const Gaussian f;
  const V2 x(0.7, -0.3);
  const double t = 0.37, h = 1e-3;
  const V2 k1 = f(t, x);
  const V2 plain = rk4_step(f, t, h, x);
  const V2 supplied = rk4_step(f, t, h, x, k1);
  EXPECT_EQ(plain[0], supplied[0]);
  EXPECT_EQ(plain[1], supplied[1]);
}

TEST(Dp45, DefaultOptionsAreValid) { EXPECT_EQ(Dp45Options{}.validate(), std::nullopt); }

TEST(Dp45, InvalidOptionsAreNamed) {
  Dp45Options o;
  o.rtol = -1e-6;
  EXPECT_EQ(o.validate(), "dp45.rtol = -1e-06: must be finite and >= 0");
  o = Dp45Options{};
  o.h_max = 1e-12;
  EXPECT_EQ(o.validate(), "dp45.h_max = 1e-12: must be finite and >= dp45.h_min");
  o = Dp45Options{};
  o.max_steps = 0;
  EXPECT_EQ(o.validate(), "dp45.max_steps = 0: must be at least 1");
}

// Prothero–Robinson x0' = -lambda (x0 - cos t) - sin t with a fast initial transient
// (x0 = cos t + e^(-lambda t) from x0(0) = 2), next to the Gaussian x1' = -2 t x1: the step
// must be small in the transient and is bounded by stability afterwards.
struct ProtheroRobinson {
  double lambda = 500.0;
  V2 operator()(double t, const V2& x) const {
    return V2(-lambda * (x[0] - std::cos(t)) - std::sin(t), -2.0 * t * x[1]);
  }
  V2 exact(double t) const { return V2(std::cos(t) + std::exp(-lambda * t), std::exp(-t * t)); }
};

TEST(Dp45, MeetsToleranceOnStiffTransient) {
  const ProtheroRobinson f;
  for (double rtol : {1e-6, 1e-8}) {
    Dp45Options o;
    o.rtol = rtol;
    o.atol = 1e-2 * rtol;
    Dp45Stats stats;
    V2 x = f.exact(0.0);
    double h = -1.0;
    ASSERT_TRUE(dp45_advance<2>(f, 0.0, 3.0, x, h, o, stats));
    EXPECT_LE((x - f.exact(3.0)).cwiseAbs().maxCoeff(), 10.0 * rtol) << "rtol = " << rtol;
    EXPECT_EQ(stats.evaluations, 1 + 6 * (stats.accepted + stats.rejected));
  }
}

// With the tolerance out of the way and h_min = h_max the method runs at a fixed step and
// must show its fifth order (error ratio 32 per halving): this checks the tableau.
TEST(Dp45, IsFifthOrderAtFixedStep) {
  auto error = [](int n) {
    Dp45Options o;
    o.rtol = 1.0;
    o.atol = 1.0;
    o.h_max = 2.0 / n;
    o.h_min = o.h_max;
    Dp45Stats stats;
    V2 x = Rotation::exact(0.0);
    double h = o.h_max;
    EXPECT_TRUE(dp45_advance<2>(Rotation{}, 0.0, 2.0, x, h, o, stats));
    EXPECT_EQ(stats.rejected, 0);
    return (x - Rotation::exact(2.0)).norm();
  };
  for (int n : {10, 20, 40}) {
    const double ratio = error(n) / error(2 * n);
    EXPECT_GE(ratio, 28.0) << "n = " << n;
    EXPECT_LE(ratio, 36.0) << "n = " << n;
  }
}

// Kepler orbit with eccentricity 0.6, x = (q1, q2, p1, p2), period 2 pi, back to the start.
// Global error grows along the orbit, so it is not bounded by rtol; it must still shrink
// with the tolerance, and the varying curvature must exercise step rejection.
using V4 = StateVec<4>;
struct Kepler {
  V4 operator()(double, const V4& x) const {
    const double r3 = std::pow(x[0] * x[0] + x[1] * x[1], 1.5);
    return V4(x[2], x[3], -x[0] / r3, -x[1] / r3);
  }
};

TEST(Dp45, ErrorFollowsToleranceOnEccentricOrbit) {
  constexpr double ecc = 0.6;
  const V4 start(1.0 - ecc, 0.0, 0.0, std::sqrt((1.0 + ecc) / (1.0 - ecc)));
  auto run = [&](double rtol, Dp45Stats& stats) {
    Dp45Options o;
    o.rtol = rtol;
    o.atol = 1e-2 * rtol;
    V4 x = start;
    double h = -1.0;
    EXPECT_TRUE(dp45_advance<4>(Kepler{}, 0.0, 2.0 * kPi, x, h, o, stats));
    return (x - start).cwiseAbs().maxCoeff();
  };
  Dp45Stats loose, tight;
  const double e_loose = run(1e-6, loose);
  const double e_tight = run(1e-10, tight);
  EXPECT_LE(e_loose, 1e-3);
  EXPECT_LE(e_tight, 1e-7);
  EXPECT_LE(e_tight, e_loose / 1e3);
  EXPECT_GT(tight.accepted, 2 * loose.accepted);
  EXPECT_GT(loose.rejected + tight.rejected, 0);
}

TEST(Dp45, LandsExactlyOnEndTime) {
  const double t1 = 0.7;  // not a multiple of any step the control picks
  double t_max = -1.0;
  auto f = [&](double t, const V2& x) -> V2 {
    t_max = std::max(t_max, t);
    return Gaussian{}(t, x);
  };
  Dp45Options o;
  o.h_initial = 0.3;
  Dp45Stats stats;
  V2 x = Gaussian::exact(0.0);
  double h = -1.0;
  ASSERT_TRUE(dp45_advance<2>(f, 0.0, t1, x, h, o, stats));
  EXPECT_EQ(t_max, t1);
  EXPECT_LE((x - Gaussian::exact(t1)).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(Dp45, CarriesStepSizeAcrossCalls) {
  Dp45Options o;
  Dp45Stats stats;
  V2 x = Rotation::exact(0.0);
  double h = -1.0;
  for (int k = 0; k < 100; ++k)
    ASSERT_TRUE(dp45_advance<2>(Rotation{}, 0.1 * k, 0.1 * (k + 1), x, h, o, stats));
  EXPECT_LE((x - Rotation::exact(10.0)).norm(), 1e-6);
  // With h restarting at h_initial = 1e-3 every call, each interval would take many steps.
  EXPECT_LE(stats.accepted, 400);
  EXPECT_GT(h, 1e-3);
}

TEST(Dp45, ZeroLengthIntervalLeavesStateAlone) {
  Dp45Stats stats;
  V2 x(1.0, 2.0);
  double h = 0.01;
  EXPECT_TRUE(dp45_advance<2>(Rotation{}, 1.0, 1.0, x, h, Dp45Options{}, stats));
  EXPECT_EQ(x, V2(1.0, 2.0));
  EXPECT_EQ(stats.evaluations, 0);
}

TEST(Dp45, ReportsFailureWhenStepBudgetRunsOut) {
  Dp45Options o;
  o.max_steps = 5;
  o.h_max = 1e-3;
  Dp45Stats stats;
  V2 x = Rotation::exact(0.0);
  double h = -1.0;
  EXPECT_FALSE(dp45_advance<2>(Rotation{}, 0.0, 1.0, x, h, o, stats));
  EXPECT_EQ(stats.accepted, 5);
}

TEST(Dp45, ReportsFailureWhenStepFallsBelowMinimum) {
  // A blow-up at t = 1: x' = x^2, x(0) = 1, x = 1 / (1 - t).
  auto f = [](double, const StateVec<1>& x) -> StateVec<1> { return x.cwiseProduct(x); };
  Dp45Options o;
  o.h_min = 1e-6;
  Dp45Stats stats;
  StateVec<1> x = StateVec<1>::Constant(1.0);
  double h = -1.0;
  EXPECT_FALSE(dp45_advance<1>(f, 0.0, 2.0, x, h, o, stats));
  EXPECT_GT(x[0], 1e3);
  EXPECT_TRUE(std::isfinite(x[0]));
}

TEST(Integrators, StepsAllocateNothing) {
  using V12 = StateVec<12>;
  auto f = [](double t, const V12& x) -> V12 { return -x + V12::Constant(std::sin(t)); };
  V12 x = V12::Constant(1.0);
  Dp45Stats stats;
  double h = -1.0;
  const long before = g_allocations;
  for (int k = 0; k < 10; ++k) {
    x = bs3_step(f, k * 1e-3, 1e-3, x);
    x = rk4_step(f, k * 1e-3, 1e-3, x, f(k * 1e-3, x));
  }
  const bool ok = dp45_advance<12>(f, 0.0, 1.0, x, h, Dp45Options{}, stats);
  EXPECT_EQ(g_allocations - before, 0);
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace quadtune
