// Which cases run outside the SIMD lanes, and why (tuner/evaluation/lane_coverage.hpp): the report that
// `tune --dry-run`, the first progress line and tune.log give.
#include <gtest/gtest.h>

#include "core/simd/lane_batch.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "job_builder.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/lane_coverage.hpp"

namespace quadtune {
namespace {

// Two perturbed scenarios crossed with 3 draws of the mass, one with every effect the lanes
// take (a rotor lag, a delay, turbulence), integrated by `method`.
JobSpec two_scenarios(IntegratorMethod method = IntegratorMethod::BS3) {
  return testing::JobBuilder()
      .max_evaluations(100)
      .shared([method](Scenario& s) { s.method = method; })
      .scenario("perturbed").label("calm")
      .scenario("perturbed", [](Scenario& s) {
        s.rotor_time_constant = 0.02;
        s.measurement_delay = 0.004;
        s.turbulence_w20 = 3.0;
      }).label("laggy")
      .uncertainty(3)
      .uniform("m", 0.1)
      .spec("j.toml");
}

TEST(LaneCoverage, NamesEachRefusedScenarioWithItsCasesAndTheLanesOwnReason) {
  const JobSpec job = two_scenarios(IntegratorMethod::DP45);
  const CaseSet cases = CaseSet::for_tuning(job);
  const auto why = lanes_unsupported(cases.setup(1));
  ASSERT_TRUE(why) << "the lanes take DP45 now: pick another setup for this test";
  const auto out = outside_lanes(cases, job);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], "scenario \"calm\" (3 cases) runs one run at a time, outside the SIMD lanes: " + *why);
  EXPECT_EQ(out[1], "scenario \"laggy\" (3 cases) runs one run at a time, outside the SIMD lanes: " + *why);
}

TEST(LaneCoverage, TheLanesTakeTheRotorLagTheDelayAndTurbulence) {
  const JobSpec job = two_scenarios();
  EXPECT_TRUE(outside_lanes(CaseSet::for_tuning(job), job).empty());
}

TEST(LaneCoverage, IsEmptyWhenTheLanesTakeEveryCase) {
  const JobSpec job = testing::JobBuilder().max_evaluations(100).scenario("perturbed").spec("j.toml");
  EXPECT_TRUE(outside_lanes(CaseSet::for_tuning(job), job).empty());
}

TEST(LaneCoverage, SaysOnceThatEveryCaseRunsAloneWhenTheLanesAreOff) {
  const JobSpec job = two_scenarios();
  set_lane_target(LaneTarget::Off);
  const auto out = outside_lanes(CaseSet::for_tuning(job), job);
  set_lane_target(LaneTarget::Auto);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], "every case (6 cases) runs one at a time: the lanes are off (--simd off)");
}

}  // namespace
}  // namespace quadtune
