// No heap allocation inside the simulation's step loop (issue 7): this file replaces the
// global operator new/delete with counting versions, so every allocation of the process is
// seen. Set-up may allocate (the task's segment table, the summary's sentence); the loop may
// not. Two proofs, for all four controllers, nominal and perturbed:
//  - without a SampleSink (a tuning run): the 25 s task in 100,000 steps (h = 0.25 ms)
//    allocates exactly as often as in 25,000 steps (h = 1 ms): only the step differs, so the
//    set-up is the same, and one allocation per step would show as 75,000 more. (A longer
//    step cannot serve: WC at paper gains diverges from h = 2 ms.)
//  - with a sink that reads the counter at every sample: the count does not move from the
//    first sample to the last.
#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "counting_allocator.hpp"


namespace quadtune {
namespace {

struct Case {
  ControllerKind controller;
  PlantCase plant;
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(controller_kind_label(info.param.controller)) + "_" +
         std::string(plant_case_name(info.param.plant));
}

Scenario scenario_of(const Case& c, double step) {
  Scenario s;
  s.plant = c.plant;
  s.step = step;
  return s;
}

struct Counted {
  long allocations = 0;
  RunSummary summary;
};

Counted counted_run(const Scenario& s, const GainSet& gains, SampleSink* sink = nullptr) {
  Counted c;
  const long before = g_allocations.load();
  c.summary = simulate(s, gains, sink);
  c.allocations = g_allocations.load() - before;
  return c;
}

/// Reads the allocation counter at every grid sample; does not allocate itself.
class CounterProbe final : public SampleSink {
 public:
  void record(const Sample&) override {
    const long now = g_allocations.load();
    if (samples_ == 0) first_ = now;
    last_ = now;
    ++samples_;
  }
  long first_ = 0, last_ = 0, samples_ = 0;
};

class StepLoop : public ::testing::TestWithParam<Case> {};

TEST_P(StepLoop, A100000StepRunAllocatesExactlyAsOftenAsA25000StepRun) {
  const GainSet gains = paper_gains(GetParam().controller);
  // One run first: function-local tables (schemas, controller traits) are built on first
  // use, once per process, and must not be charged to whichever run happens to go first.
  (void)simulate(scenario_of(GetParam(), 1e-3), gains);
  const Counted long_run = counted_run(scenario_of(GetParam(), 2.5e-4), gains);
  const Counted short_run = counted_run(scenario_of(GetParam(), 1e-3), gains);
  ASSERT_FALSE(long_run.summary.diverged) << long_run.summary.sentence;
  ASSERT_FALSE(short_run.summary.diverged) << short_run.summary.sentence;
  EXPECT_EQ(long_run.summary.steps, 100000);
  EXPECT_EQ(short_run.summary.steps, 25000);
  // The counter sees the set-up's allocations, so an equal count is not a counter that
  // never moves.
  EXPECT_GT(long_run.allocations, 0);
  EXPECT_EQ(long_run.allocations, short_run.allocations);
}

TEST_P(StepLoop, AllocationCountDoesNotMoveFromFirstSampleToLast) {
  CounterProbe probe;
  const Counted run = counted_run(scenario_of(GetParam(), 1e-3), paper_gains(GetParam().controller),
                                  &probe);
  ASSERT_FALSE(run.summary.diverged) << run.summary.sentence;
  EXPECT_EQ(probe.samples_, 25001);
  EXPECT_EQ(probe.last_, probe.first_);
}

INSTANTIATE_TEST_SUITE_P(
    AllControllers, StepLoop,
    ::testing::Values(Case{ControllerKind::PC, PlantCase::Nominal},
                    Case{ControllerKind::PC, PlantCase::Perturbed},
                    Case{ControllerKind::WC, PlantCase::Nominal},
                    Case{ControllerKind::WC, PlantCase::Perturbed},
                    Case{ControllerKind::MC, PlantCase::Nominal},
                    Case{ControllerKind::MC, PlantCase::Perturbed},
                    Case{ControllerKind::SC, PlantCase::Nominal},
                    Case{ControllerKind::SC, PlantCase::Perturbed}),
    case_name);

std::string* volatile g_escape = nullptr;  // keeps the compiler from eliding the new

TEST(CountingAllocator, CountsEveryNew) {
  const long before = g_allocations.load();
  g_escape = new std::string(100, 'x');  // the object and its buffer
  const long after = g_allocations.load();
  delete g_escape;
  EXPECT_EQ(after - before, 2);
}

}  // namespace
}  // namespace quadtune
