// No heap allocation inside the step loop with the new effects on (issue 12; the pattern of
// tests/allocation_test.cpp): rotor lag, measurement delay, Dryden turbulence and offsets, on
// the perturbed plant (noise, drag, gyroscopic torque). The delay's ring of past grid states
// is sized once before the loop, so a run 4x as long in steps (whose ring is 4x as long too)
// allocates exactly as often; and the allocation counter does not move from the first
// recorded sample to the last.
#include <string>

#include <gtest/gtest.h>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "counting_allocator.hpp"

namespace quadtune {
namespace {

/// WC at the paper's gains flies with at most about 1.1 ms of delay (docs/model.md): 0.25 ms
/// is one step of the long run and rounds to none (a held grid sample) in the short one.
Scenario all_effects(ControllerKind k, double step) {
  Scenario s;
  s.plant = PlantCase::Perturbed;
  s.step = step;
  s.wind_I = Vec3(1.0, 0.5, 0.0);
  s.turbulence_w20 = 5.0;
  s.rotor_time_constant = 0.005;
  s.measurement_delay = k == ControllerKind::WC ? 2.5e-4 : 0.001;
  s.initial_position_offset = Vec3(0.05, 0.0, 0.0);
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

class EffectsLoop : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(EffectsLoop, A100000StepRunAllocatesExactlyAsOftenAsA25000StepRun) {
  const GainSet gains = paper_gains(GetParam());
  // One run first: function-local tables (schemas, controller traits) are built on first
  // use, once per process, and must not be charged to whichever run happens to go first.
  (void)simulate(all_effects(GetParam(), 1e-3), gains);
  const Counted long_run = counted_run(all_effects(GetParam(), 2.5e-4), gains);
  const Counted short_run = counted_run(all_effects(GetParam(), 1e-3), gains);
  ASSERT_FALSE(long_run.summary.diverged) << long_run.summary.sentence;
  ASSERT_FALSE(short_run.summary.diverged) << short_run.summary.sentence;
  EXPECT_EQ(long_run.summary.steps, 100000);
  EXPECT_EQ(short_run.summary.steps, 25000);
  EXPECT_GT(long_run.allocations, 0);
  EXPECT_EQ(long_run.allocations, short_run.allocations);
}

TEST_P(EffectsLoop, AllocationCountDoesNotMoveFromFirstSampleToLast) {
  CounterProbe probe;
  const Counted run = counted_run(all_effects(GetParam(), 1e-3), paper_gains(GetParam()), &probe);
  ASSERT_FALSE(run.summary.diverged) << run.summary.sentence;
  EXPECT_EQ(probe.samples_, 25001);
  EXPECT_EQ(probe.last_, probe.first_);
}

INSTANTIATE_TEST_SUITE_P(AllControllers, EffectsLoop,
                         ::testing::Values(ControllerKind::PC, ControllerKind::WC,
                                           ControllerKind::MC, ControllerKind::SC),
                         [](const ::testing::TestParamInfo<ControllerKind>& i) {
                           return std::string(controller_kind_label(i.param));
                         });

}  // namespace
}  // namespace quadtune
