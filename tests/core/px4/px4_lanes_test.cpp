// The px4 closed loop in SIMD lanes (core/px4/px4_loop.hpp, docs/model.md#simulations-in-lanes):
// at every instruction set this machine has (AVX-512: 8 lanes, AVX2: 4, SSE4 and the baseline:
// 2), each lane's metrics equal its scalar run's bit for bit, with lanes that differ in
// airframe, wind, delay and PX4 parameters, one that diverges early, and batches of 1, 3 and 8.
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/lane_math.hpp"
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

void expect_same(const Px4Metrics& lanes, const Px4Metrics& scalar, const std::string& what) {
  EXPECT_EQ(lanes.pos_rms, scalar.pos_rms) << what;
  EXPECT_EQ(lanes.pos_max, scalar.pos_max) << what;
  EXPECT_EQ(lanes.att_rms_deg, scalar.att_rms_deg) << what;
  EXPECT_EQ(lanes.J_track, scalar.J_track) << what;
  EXPECT_EQ(lanes.P_wrench_rms, scalar.P_wrench_rms) << what;
  EXPECT_EQ(lanes.P_wrench_mean, scalar.P_wrench_mean) << what;
  EXPECT_EQ(lanes.P_shaft_mean, scalar.P_shaft_mean) << what;
  EXPECT_EQ(lanes.P_copper_mean, scalar.P_copper_mean) << what;
  EXPECT_EQ(lanes.P_elec_mean, scalar.P_elec_mean) << what;
  EXPECT_EQ(lanes.L, scalar.L) << what;
  EXPECT_EQ(lanes.t_settle_5cm, scalar.t_settle_5cm) << what;
  EXPECT_EQ(lanes.step_overshoot, scalar.step_overshoot) << what;
  EXPECT_EQ(lanes.alloc_saturated_frac, scalar.alloc_saturated_frac) << what;
  EXPECT_EQ(lanes.diverged, scalar.diverged) << what;
  EXPECT_EQ(lanes.t_div, scalar.t_div) << what;
  EXPECT_EQ(lanes.T_flown, scalar.T_flown) << what;
  EXPECT_EQ(lanes.pos_update_failed, scalar.pos_update_failed) << what;
  EXPECT_EQ(lanes.peak_tilt, scalar.peak_tilt) << what;
  EXPECT_EQ(lanes.peak_current, scalar.peak_current) << what;
  EXPECT_EQ(lanes.hover_thrust, scalar.hover_thrust) << what;
  EXPECT_EQ(lanes.hover_thrust_trim, scalar.hover_thrust_trim) << what;
  EXPECT_EQ(lanes.hover_rotor_speed, scalar.hover_rotor_speed) << what;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(lanes.final_position[i], scalar.final_position[i]) << what << " final_position[" << i << "]";
    EXPECT_EQ(lanes.final_velocity[i], scalar.final_velocity[i]) << what << " final_velocity[" << i << "]";
    EXPECT_EQ(lanes.final_omega[i], scalar.final_omega[i]) << what << " final_omega[" << i << "]";
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(lanes.final_q[i], scalar.final_q[i]) << what << " final_q[" << i << "]";
    EXPECT_EQ(lanes.final_rotor_speed[i], scalar.final_rotor_speed[i]) << what << " final_rotor_speed[" << i << "]";
  }
}

// Eight runs that differ in what a lane may: airframe, wind, delay and PX4 parameters (gains,
// allocation method and slew, thrust curve, filters, yaw weight, acceleration coupling), the
// last with rate gains a hundred times PX4's, which diverges after 3.7 s of px4-step.
struct Batch {
  std::vector<Airframe> airframes;
  std::vector<CascadeSettings> settings;
  std::vector<Px4LaneRun> runs;
};

Batch eight_runs() {
  Batch b;
  const CascadeSettings x500 = x500_settings();
  b.airframes.assign(8, Airframe{});
  b.settings.assign(8, x500);
  b.airframes[1].mass *= 1.25;
  b.airframes[2].Izz *= 1.4;
  b.airframes[2].tau_up = 0.02;
  b.settings[3].rate.p = b.settings[3].rate.p * 1.3f;
  b.settings[3].position.vel_p = b.settings[3].position.vel_p * 0.8f;
  b.settings[3].attitude.p = b.settings[3].attitude.p * 1.2f;
  b.settings[4].ca_method = 0;
  b.settings[4].thr_mdl_fac = 0.3f;
  b.settings[4].rotors[1].slew = 0.05f;
  b.settings[5].gyro_cutoff_hz = 0.f;  // no rate low-pass
  b.settings[5].attitude.yaw_weight = 0.7f;
  b.settings[5].position.decouple_acceleration = false;
  b.settings[6].position.vel_i = b.settings[6].position.vel_i * 2.f;
  b.airframes[6].c_d *= 2.0;
  b.settings[7].rate.p = b.settings[7].rate.p * 100.f;
  b.runs.resize(8);
  for (std::size_t i = 0; i < 8; ++i) b.runs[i] = Px4LaneRun{&b.airframes[i], &b.settings[i]};
  b.runs[1].wind_ned = {2.0, -1.0, 0.0};
  b.runs[2].delay = 0.005;
  b.runs[5].wind_ned = {0.0, 3.0, 0.5};
  b.runs[5].delay = 0.0015;
  b.runs[6].delay = 0.001;
  return b;
}

Px4Metrics scalar_of(const Px4LaneRun& run, RunOptions o) {
  o.wind_ned = run.wind_ned;
  o.delay = run.delay;
  return simulate_px4(*run.airframe, *run.settings, o);
}

void expect_batch_equal(std::span<const Px4LaneRun> runs, const RunOptions& o, const std::string& what) {
  const std::vector<Px4Metrics> lanes = simulate_px4_lanes(runs, o);
  ASSERT_EQ(lanes.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i)
    expect_same(lanes[i], scalar_of(runs[i], o), what + " run " + std::to_string(i));
}

class Px4Lanes : public ::testing::TestWithParam<LaneTarget> {
 protected:
  void SetUp() override {
    if (const auto why = lane_target_unavailable(GetParam())) GTEST_SKIP() << *why;
    set_lane_target(GetParam());
  }
  void TearDown() override { set_lane_target(LaneTarget::Auto); }
};

TEST_P(Px4Lanes, EachLaneEqualsItsScalarRunBitForBit) {
  const Batch b = eight_runs();
  RunOptions o;
  o.task = Task::step;
  o.duration = 4.0;
  const std::string isa = std::string(lane_target_name(GetParam())) + " (" + std::to_string(px4_lane_width()) + " lanes)";
  expect_batch_equal(b.runs, o, isa + " px4-step, 8 runs");
  // A diverging lane stops counting there, the others fly on.
  const std::vector<Px4Metrics> m = simulate_px4_lanes(b.runs, o);
  EXPECT_TRUE(m[7].diverged);
  EXPECT_LT(*m[7].t_div, 4.0);
  for (int i = 0; i < 7; ++i) EXPECT_FALSE(m[i].diverged) << i;

  RunOptions helix;
  helix.task = Task::helix;
  helix.duration = 3.0;
  expect_batch_equal(std::span(b.runs).subspan(4, 3), helix, isa + " px4-helix, 3 runs");

  RunOptions hover;
  hover.task = Task::hover;
  hover.duration = 2.0;
  hover.quantize_esc = true;
  hover.hover = HoverThrust::param;
  expect_batch_equal(std::span(b.runs).subspan(1, 1), hover, isa + " px4-hover, 1 run");
}

TEST_P(Px4Lanes, ADivergingLaneAmongOthersKeepsItsScalarMetrics) {
  // Rate gains 300 times PX4's diverge after 2.5 s of px4-p2p; the lanes beside it differ in
  // mass, wind and delay.
  Batch b = eight_runs();
  b.settings[0].rate.p = b.settings[0].rate.p * 300.f;
  RunOptions o;
  o.task = Task::p2p;
  o.duration = 3.0;
  const std::vector<Px4Metrics> m = simulate_px4_lanes(std::span(b.runs).subspan(0, 3), o);
  EXPECT_TRUE(m[0].diverged);
  expect_batch_equal(std::span(b.runs).subspan(0, 3), o, std::string(lane_target_name(GetParam())) + " px4-p2p");
}

INSTANTIATE_TEST_SUITE_P(EveryTarget, Px4Lanes,
                         ::testing::Values(LaneTarget::Avx512, LaneTarget::Avx2, LaneTarget::Sse4, LaneTarget::Baseline),
                         [](const auto& info) { return std::string(lane_target_name(info.param)); });

// The laws clamp with C's fmin and fmax; their lanes must give each pair, signed zeros and NaN
// included, the bits the scalar functions give.
template <class S>
void expect_fmin_fmax_as_libm() {
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  const S values[] = {S(0), -S(0), S(1), S(-2.5), nan, inf, -inf, S(1e-30)};
  auto bits = [](S x) {
    std::uint64_t b = 0;
    std::memcpy(&b, &x, sizeof x);
    return b;
  };
  for (S a : values)
    for (S b : values) {
      const Lanes<2, S> la(a), lb(b);
      EXPECT_EQ(bits(fmax_of(la, lb)[0]), bits(fmax_of(a, b))) << "fmax(" << a << ", " << b << ")";
      EXPECT_EQ(bits(fmin_of(la, lb)[1]), bits(fmin_of(a, b))) << "fmin(" << a << ", " << b << ")";
    }
}

TEST(Px4LaneMath, FminAndFmaxLanesAreLibmsBits) {
  expect_fmin_fmax_as_libm<float>();
  expect_fmin_fmax_as_libm<double>();
}

TEST(Px4LanesBatch, RefusesNoRunsTooManyAndAnotherLoopSchedule) {
  const Batch b = eight_runs();
  RunOptions o;
  o.duration = 0.1;
  try {
    (void)simulate_px4_lanes({}, o);
    FAIL() << "an empty batch ran";
  } catch (const SettingsError& e) {
    EXPECT_STREQ(e.what(), "simulate_px4_lanes: 0 runs: expected 1 to 8");
  }
  std::vector<Px4LaneRun> nine(b.runs);
  nine.push_back(b.runs[0]);
  EXPECT_THROW((void)simulate_px4_lanes(nine, o), SettingsError);

  CascadeSettings slow = b.settings[0];
  slow.position_period_us = 20000;
  const Px4LaneRun mixed[2] = {b.runs[0], Px4LaneRun{&b.airframes[0], &slow}};
  try {
    (void)simulate_px4_lanes(mixed, o);
    FAIL() << "a batch of two loop schedules ran";
  } catch (const SettingsError& e) {
    EXPECT_STREQ(e.what(),
                 "runs[1]: its loop periods (gyro 2500 us, rate / 1, attitude / 2, position 20000 us) differ from "
                 "runs[0]'s; a lane batch shares its loop schedule, so run it in another batch");
  }
  Px4LaneRun bad_delay = b.runs[0];
  bad_delay.delay = 0.0007;
  try {
    (void)simulate_px4_lanes(std::span(&bad_delay, 1), o);
    FAIL() << "a delay of 1.4 steps ran";
  } catch (const SettingsError& e) {
    EXPECT_STREQ(e.what(), "runs[0]: delay = 0.000700 s: must be a whole number of plant steps of 500 us");
  }
}

}  // namespace
}  // namespace quadtune::px4
