// Which cases run outside the SIMD lanes, and why (tuner/evaluation/lane_coverage.hpp): the report that
// `tune --dry-run`, the first progress line and tune.log give.
#include <gtest/gtest.h>

#include "core/simd/lane_batch.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/lane_coverage.hpp"

namespace quadtune {
namespace {

const char* kTwoScenarios = R"([controller]
kind = "pc"
[budget]
max_evaluations = 100
[[scenarios]]
label = "calm"
plant = "perturbed"
[[scenarios]]
label = "laggy"
plant = "perturbed"
rotor_time_constant = 0.02
[uncertainty]
samples = 3
m = { dist = "uniform", rel = 0.1 }
)";

TEST(LaneCoverage, NamesEachRefusedScenarioWithItsCasesAndTheLanesOwnReason) {
  const JobSpec job = parse_job_text(kTwoScenarios, "j.toml", ".");
  const CaseSet cases = CaseSet::for_tuning(job);
  const auto why = lanes_unsupported(cases.setup(1));
  ASSERT_TRUE(why) << "the lanes take a rotor lag now: pick another effect for this test";
  const auto out = outside_lanes(cases, job);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], "scenario \"laggy\" (3 cases) runs one run at a time, outside the SIMD lanes: " + *why);
}

TEST(LaneCoverage, IsEmptyWhenTheLanesTakeEveryCase) {
  const JobSpec job = parse_job_text(
      "[controller]\nkind = \"pc\"\n[budget]\nmax_evaluations = 100\n[[scenarios]]\nplant = \"perturbed\"\n",
      "j.toml", ".");
  EXPECT_TRUE(outside_lanes(CaseSet::for_tuning(job), job).empty());
}

TEST(LaneCoverage, SaysOnceThatEveryCaseRunsAloneWhenTheLanesAreOff) {
  const JobSpec job = parse_job_text(kTwoScenarios, "j.toml", ".");
  set_lane_target(LaneTarget::Off);
  const auto out = outside_lanes(CaseSet::for_tuning(job), job);
  set_lane_target(LaneTarget::Auto);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], "every case (6 cases) runs one at a time: the lanes are off (--simd off)");
}

}  // namespace
}  // namespace quadtune
