// A diverging candidate costs only the time until divergence (issue 7): the run stops at the
// first grid check that fails, so its work (steps, right-hand-side evaluations) is the
// fraction t_div / Ts of a full run. Stated on the summary's counts rather than wall time,
// so the test is deterministic on a loaded machine; bench_simulation times the same gains.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"

namespace quadtune {
namespace {

GainSet pc_with(const std::string& gain, double value) {
  GainSet g = paper_gains(ControllerKind::PC);
  const auto it = std::find(g.names.begin(), g.names.end(), gain);
  g.values[it - g.names.begin()] = value;
  return g;
}

void expect_work_matches_time_reached(const RunSummary& r, const Scenario& s) {
  EXPECT_EQ(r.steps, std::lround(r.t_end / s.step));
  EXPECT_EQ(r.samples, r.steps);  // the sample at t_div fails the check and is not scored
  EXPECT_EQ(r.solver_evaluations, 3 * r.steps + 1);  // BS3: three stages per step
}

TEST(EarlyDivergence, HugeAttitudeGainStopsWithinTheFirstTenthOfASecond) {
  const Scenario s;
  const RunSummary r = simulate(s, pc_with("k_phi", 100.0));
  ASSERT_TRUE(r.diverged);
  EXPECT_EQ(r.status, RunStatus::DivergedTilt);
  EXPECT_LT(r.t_end, 0.1);
  expect_work_matches_time_reached(r, s);
  EXPECT_LT(r.steps, 100);  // of 25,000
  EXPECT_DOUBLE_EQ(r.objective, divergence_penalty(s.divergence, r.t_end, r.Ts));
}

TEST(EarlyDivergence, HugeIntegralGainCostsTheFractionOfARunUntilDivergence) {
  const Scenario s;
  const RunSummary full = simulate(s, paper_gains(ControllerKind::PC));
  const RunSummary r = simulate(s, pc_with("ki_x", 1000.0));
  ASSERT_FALSE(full.diverged);
  ASSERT_TRUE(r.diverged);
  EXPECT_EQ(r.status, RunStatus::DivergedPosition);
  EXPECT_GT(r.t_end, 1.0);
  EXPECT_LT(r.t_end, 0.5 * r.Ts);
  expect_work_matches_time_reached(r, s);
  // The work done is the time reached over the task's duration, to one step.
  EXPECT_NEAR(static_cast<double>(r.solver_evaluations) / full.solver_evaluations,
              r.t_end / r.Ts, 1e-4);
}

}  // namespace
}  // namespace quadtune
