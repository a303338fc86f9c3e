// Dryden gusts on the px4 plant's wind (core/px4/px4_loop.hpp, docs/px4.md#rotor-drag-wind-and-delay):
// W20 = 0 is the calm run bit for bit, gusts move the vehicle, a seed decides them, and a lane
// batch with mixed W20 and seeds gives each lane its scalar run's bits at every instruction set.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/params_file.hpp"
#include "core/px4/px4_run.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/simd/px4_lane_targets.hpp"

namespace quadtune::px4 {
namespace {

CascadeSettings x500_settings() {
  const ParamsFile file = read_params_file(std::string(QUADTUNE_SOURCE_DIR) + "/data/px4/x500-default.params");
  return cascade_settings(file.params);
}

void expect_same(const Px4Metrics& a, const Px4Metrics& b, const std::string& what) {
  EXPECT_EQ(a.pos_rms, b.pos_rms) << what;
  EXPECT_EQ(a.pos_max, b.pos_max) << what;
  EXPECT_EQ(a.att_rms_deg, b.att_rms_deg) << what;
  EXPECT_EQ(a.J_track, b.J_track) << what;
  EXPECT_EQ(a.P_wrench_rms, b.P_wrench_rms) << what;
  EXPECT_EQ(a.P_shaft_mean, b.P_shaft_mean) << what;
  EXPECT_EQ(a.P_copper_mean, b.P_copper_mean) << what;
  EXPECT_EQ(a.L, b.L) << what;
  EXPECT_EQ(a.t_settle_5cm, b.t_settle_5cm) << what;
  EXPECT_EQ(a.step_overshoot, b.step_overshoot) << what;
  EXPECT_EQ(a.alloc_saturated_frac, b.alloc_saturated_frac) << what;
  EXPECT_EQ(a.diverged, b.diverged) << what;
  EXPECT_EQ(a.T_flown, b.T_flown) << what;
  EXPECT_EQ(a.peak_tilt, b.peak_tilt) << what;
  EXPECT_EQ(a.peak_current, b.peak_current) << what;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.final_position[i], b.final_position[i]) << what << " final_position[" << i << "]";
    EXPECT_EQ(a.final_velocity[i], b.final_velocity[i]) << what << " final_velocity[" << i << "]";
  }
  for (int i = 0; i < 4; ++i) EXPECT_EQ(a.final_q[i], b.final_q[i]) << what << " final_q[" << i << "]";
}

RunOptions hover_in_wind(double w20, std::uint64_t seed) {
  RunOptions o;
  o.task = Task::hover;
  o.duration = 3.0;
  o.wind_ned = {2.0, 1.0, 0.0};
  o.turbulence_w20 = w20;
  o.turbulence_seed = seed;
  return o;
}

TEST(Px4Turbulence, ZeroW20IsTheCalmRunBitForBit) {
  const Airframe a;
  const CascadeSettings s = x500_settings();
  RunOptions calm = hover_in_wind(0.0, 1);
  const Px4Metrics with_field = simulate_px4(a, s, calm);
  RunOptions plain;
  plain.task = Task::hover;
  plain.duration = 3.0;
  plain.wind_ned = calm.wind_ned;
  expect_same(with_field, simulate_px4(a, s, plain), "w20 = 0");
  // The seed of a calm run is not read.
  calm.turbulence_seed = 99;
  expect_same(simulate_px4(a, s, calm), with_field, "w20 = 0, another seed");
}

TEST(Px4Turbulence, GustsMoveTheVehicleAndTheSeedDecidesThem) {
  const Airframe a;
  const CascadeSettings s = x500_settings();
  const Px4Metrics calm = simulate_px4(a, s, hover_in_wind(0.0, 1));
  const Px4Metrics gusty = simulate_px4(a, s, hover_in_wind(10.0, 1));
  EXPECT_FALSE(gusty.diverged);
  EXPECT_NE(gusty.pos_rms, calm.pos_rms);
  expect_same(simulate_px4(a, s, hover_in_wind(10.0, 1)), gusty, "same seed");
  const Px4Metrics other = simulate_px4(a, s, hover_in_wind(10.0, 2));
  EXPECT_NE(other.pos_rms, gusty.pos_rms);
  EXPECT_NE(other.final_position.x(), gusty.final_position.x());
}

TEST(Px4Turbulence, StrongGustsWorsenTheTrackingOfAStep) {
  // On a short hover the start's transient dominates and a gust may as well help it; over ten
  // seconds of px4-step, W20 = 20 m/s (strong low-altitude air) costs each seed tracking.
  const Airframe a;
  const CascadeSettings s = x500_settings();
  RunOptions o = hover_in_wind(0.0, 1);
  o.task = Task::step;
  o.duration = 10.0;
  const double calm = simulate_px4(a, s, o).pos_rms;
  o.turbulence_w20 = 20.0;
  for (std::uint64_t seed : {1, 2, 3}) {
    o.turbulence_seed = seed;
    EXPECT_GT(simulate_px4(a, s, o).pos_rms, calm * 1.1) << "seed " << seed;
  }
}

TEST(Px4Turbulence, NeedsRotorDragAndAUsableW20) {
  const Airframe a;
  const CascadeSettings s = x500_settings();
  RunOptions o = hover_in_wind(5.0, 1);
  o.wind_ned.setZero();
  o.rotor_drag = false;
  try {
    (void)simulate_px4(a, s, o);
    FAIL() << "turbulence without rotor drag was flown";
  } catch (const SettingsError& e) {
    EXPECT_NE(std::string(e.what()).find("rotor drag"), std::string::npos) << e.what();
  }
  o.rotor_drag = true;
  o.turbulence_w20 = -1.0;
  try {
    (void)simulate_px4(a, s, o);
    FAIL() << "a negative W20 was flown";
  } catch (const SettingsError& e) {
    EXPECT_NE(std::string(e.what()).find("turbulence.w20"), std::string::npos) << e.what();
  }
}

class Px4TurbulenceLanes : public ::testing::TestWithParam<LaneTarget> {
 protected:
  void SetUp() override {
    if (const auto why = lane_target_unavailable(GetParam())) GTEST_SKIP() << *why;
    set_lane_target(GetParam());
  }
  void TearDown() override { set_lane_target(LaneTarget::Auto); }
};

TEST_P(Px4TurbulenceLanes, MixedW20AndSeedsEqualTheirScalarRuns) {
  const CascadeSettings x500 = x500_settings();
  std::vector<Airframe> airframes(8);
  airframes[3].mass *= 1.2;
  std::vector<Px4LaneRun> runs(8);
  const double w20[8] = {0.0, 8.0, 8.0, 15.0, 0.0, 4.0, 8.0, 12.0};
  const std::uint64_t seed[8] = {1, 1, 2, 3, 7, 4, 1, 5};
  for (std::size_t i = 0; i < 8; ++i) {
    runs[i] = Px4LaneRun{&airframes[i], &x500};
    runs[i].turbulence_w20 = w20[i];
    runs[i].turbulence_seed = seed[i];
  }
  runs[1].wind_ned = {2.0, -1.0, 0.0};
  runs[4].wind_ned = {0.0, 3.0, 0.5};
  runs[5].wind_ned = {-1.0, 0.0, 0.0};
  runs[6].delay = 0.001;
  RunOptions o;
  o.task = Task::step;
  o.duration = 2.0;
  const std::string isa(lane_target_name(GetParam()));
  for (std::size_t n : {std::size_t{8}, std::size_t{3}}) {
    const std::vector<Px4Metrics> lanes = simulate_px4_lanes(std::span(runs).subspan(8 - n, n), o);
    for (std::size_t j = 0; j < n; ++j) {
      const Px4LaneRun& r = runs[8 - n + j];
      RunOptions one = o;
      one.wind_ned = r.wind_ned;
      one.delay = r.delay;
      one.turbulence_w20 = r.turbulence_w20;
      one.turbulence_seed = r.turbulence_seed;
      expect_same(lanes[j], simulate_px4(*r.airframe, *r.settings, one),
                  isa + " batch of " + std::to_string(n) + " run " + std::to_string(8 - n + j));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryTarget, Px4TurbulenceLanes,
                         ::testing::Values(LaneTarget::Avx512, LaneTarget::Avx2, LaneTarget::Sse4, LaneTarget::Baseline),
                         [](const auto& info) { return std::string(lane_target_name(info.param)); });

}  // namespace
}  // namespace quadtune::px4
