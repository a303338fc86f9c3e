// The lane path (core/simd/lane_batch.hpp) is the scalar path run several at a time: every
// lane's RunSummary equals simulate()'s for the same run, every field bit for bit, at every
// instruction set this machine has — on the study grid's nominal and perturbed cases, on
// random gain sets, on candidates that diverge at different times, and on batches that are not
// full.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <hwy/targets.h>

#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/simulation.hpp"
#include "tests/support/same_run.hpp"
#include "tests/support/test_support.hpp"

namespace quadtune {
namespace {

using quadtune::testing::expect_same_run;

std::vector<LaneTarget> targets_here() {
  std::vector<LaneTarget> out;
  for (LaneTarget t :
       {LaneTarget::Avx512, LaneTarget::Avx2, LaneTarget::Sse4, LaneTarget::Baseline})
    if (!lane_target_unavailable(t)) out.push_back(t);
  return out;
}

struct Batch {
  std::vector<AnyController> controllers;
  std::vector<PlantSample> samples;
};

/// Lanes against the scalar path, at each target; `label` names the case in failures.
void expect_lanes_equal_scalar(const SimSetup& setup, const Batch& b, const std::string& label) {
  std::vector<RunSummary> scalar;
  for (std::size_t i = 0; i < b.controllers.size(); ++i)
    scalar.push_back(simulate(setup, b.samples[i], b.controllers[i]));
  std::vector<LaneRun> runs;
  for (std::size_t i = 0; i < b.controllers.size(); ++i)
    runs.push_back({&b.controllers[i], &b.samples[i]});
  for (LaneTarget t : targets_here()) {
    set_lane_target(t);
    std::vector<RunSummary> lanes(runs.size());
    simulate_lanes(setup, runs, lanes);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      SCOPED_TRACE(label + ", lane " + std::to_string(i) + ", target " +
                   std::string(lane_target_name(t)) + " (" + lane_target_in_use() + ")");
      expect_same_run(lanes[i], scalar[i]);
    }
  }
  set_lane_target(LaneTarget::Auto);
}

GainSet untuned(ControllerKind k) {
  return read_gain_set(
      testing::source_path("data/gains/untuned/" + std::string(controller_kind_name(k)) + ".json"));
}

/// The paper's and the untuned gains, and six random sets around the paper's (each gain times
/// a factor in [1/4, 4], log-uniform): some of those diverge.
Batch grid_batch(const Scenario& s, ControllerKind k, std::uint64_t seed) {
  const SimSetup setup = s.setup();
  const ControllerContext ctx{setup.nominal, setup.controller};
  Batch b;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-std::log(4.0), std::log(4.0));
  const GainSet paper = paper_gains(k);
  for (int i = 0; i < kLaneWidth; ++i) {
    Eigen::VectorXd v = i == 1 ? untuned(k).values : paper.values;
    if (i >= 2)
      for (Eigen::Index j = 0; j < v.size(); ++j) v[j] *= std::exp(u(rng));
    b.controllers.push_back(make_controller(k, v, ctx));
    PlantSample smp = s.sample();
    smp.noise_seed = seed + static_cast<std::uint64_t>(i);  // a stream per lane
    b.samples.push_back(smp);
  }
  return b;
}

std::string name_of(ControllerKind k, const Scenario& s, Profile p) {
  return std::string(controller_kind_name(k)) + " " + std::string(task_kind_name(s.task.kind)) +
         " " + (s.task.traj == TrajMode::T ? "T" : "NT") + " " +
         std::string(plant_case_name(s.plant)) + " " + std::string(profile_name(p));
}

void study_grid(PlantCase plant) {
  std::uint64_t seed = 1;
  for (ControllerKind k : kAllControllerKinds)
    for (TaskKind task : {TaskKind::P2P, TaskKind::Helix})
      for (TrajMode traj : {TrajMode::NT, TrajMode::T})
        for (Profile p : {Profile::Default, Profile::Paper}) {
          Scenario s;
          s.task.kind = task;
          s.task.traj = traj;
          s.plant = plant;
          apply_profile(s, p);
          expect_lanes_equal_scalar(s.setup(), grid_batch(s, k, seed++), name_of(k, s, p));
        }
}

TEST(Lanes, EqualTheScalarPathOnTheStudyGridNominal) { study_grid(PlantCase::Nominal); }

TEST(Lanes, EqualTheScalarPathOnTheStudyGridPerturbed) { study_grid(PlantCase::Perturbed); }

TEST(Lanes, EqualTheScalarPathWithClippedActuatorsRk4AndTheRmsObjective) {
  for (ControllerKind k : kAllControllerKinds) {
    Scenario s;
    s.plant = PlantCase::Perturbed;
    s.actuator = ActuatorMode::Clipped;
    s.method = IntegratorMethod::RK4;
    s.cost.objective = Objective::L_rms;
    s.cost.electrical = ElectricalTerm::AboveHover;
    expect_lanes_equal_scalar(s.setup(), grid_batch(s, k, 100), "clipped rk4 " +
                              std::string(controller_kind_name(k)));
  }
}

TEST(Lanes, EachLaneKeepsItsOwnVehicleWindNoiseAndStartAndPartialBatchesWork) {
  for (ControllerKind k : kAllControllerKinds) {
    Scenario s;
    s.plant = PlantCase::Perturbed;
    const SimSetup setup = s.setup();
    Batch b = grid_batch(s, k, 7);
    for (int i = 0; i < kLaneWidth; ++i) {
      PlantSample& smp = b.samples[static_cast<std::size_t>(i)];
      smp.truth = setup.nominal.scaled_mass_inertia(0.9 + 0.05 * i);
      smp.truth.k1e *= 1.0 + 0.1 * i;
      smp.wind_I = Vec3(0.3 * i, -0.2 * i, 0.0);
      smp.noise_variance = i % 3 == 0 ? 0.0 : 1e-6 * i;  // lanes without noise beside noisy ones
      smp.initial_position_offset = Vec3(0.01 * i, 0.0, -0.02 * i);
      smp.initial_attitude_offset = Vec3(0.0, 0.01 * i, 0.02);
    }
    expect_lanes_equal_scalar(setup, b, "own samples " + std::string(controller_kind_name(k)));
    for (int n : {1, 3, 7}) {
      Batch part;
      part.controllers.assign(b.controllers.begin(), b.controllers.begin() + n);
      part.samples.assign(b.samples.begin(), b.samples.begin() + n);
      expect_lanes_equal_scalar(setup, part, "partial " + std::to_string(n));
    }
  }
}

TEST(Lanes, LanesThatDivergeStopWithTheScalarStatusTimeAndCounts) {
  for (ControllerKind k : kAllControllerKinds) {
    Scenario s;
    const SimSetup setup = s.setup();
    const ControllerContext ctx{setup.nominal, setup.controller};
    Batch b;
    const Eigen::VectorXd paper = paper_gains(k).values;
    for (double f : {1.0, 30.0, 0.02, 8.0, 1.0, 100.0, 0.1, 3.0}) {
      b.controllers.push_back(make_controller(k, paper * f, ctx));
      b.samples.push_back(s.sample());
    }
    int diverged = 0;
    for (std::size_t i = 0; i < b.controllers.size(); ++i)
      diverged += simulate(setup, b.samples[i], b.controllers[i]).diverged ? 1 : 0;
    EXPECT_GE(diverged, 1) << "the case must contain diverging lanes";
    expect_lanes_equal_scalar(setup, b, "diverging " + std::string(controller_kind_name(k)));
  }
}

/// Counts the samples it is handed and keeps every 10th and the last.
class KeepSamples final : public SampleSink {
 public:
  void begin(long n) override { announced = n; }
  void record(const Sample& s) override {
    if (count++ % 10 == 0) samples.push_back(s);
    last = s;
  }
  long announced = -1;
  long count = 0;
  std::vector<Sample> samples;
  Sample last;
};

void expect_same_sample(const Sample& a, const Sample& b) {
  auto same = [](const auto& x, const auto& y) {
    return std::memcmp(&x, &y, sizeof x) == 0;  // bit for bit, -0 and NaN included
  };
  EXPECT_TRUE(same(a.t, b.t));
  EXPECT_TRUE(same(a.x.r_I, b.x.r_I) && same(a.x.v_I, b.x.v_I) && same(a.x.eta, b.x.eta) &&
              same(a.x.zeta_B, b.x.zeta_B));
  EXPECT_TRUE(same(a.y.r_I, b.y.r_I) && same(a.y.eta, b.y.eta) && same(a.y.eta_dot, b.y.eta_dot));
  EXPECT_TRUE(same(a.eta_d, b.eta_d) && same(a.e_pos, b.e_pos) && same(a.e_att, b.e_att));
  EXPECT_TRUE(same(a.command.F, b.command.F) && same(a.command.tau_B, b.command.tau_B));
  EXPECT_TRUE(same(a.applied.F, b.applied.F) && same(a.w, b.w) && same(a.currents, b.currents));
  EXPECT_TRUE(same(a.Pm, b.Pm) && same(a.Pe, b.Pe) && same(a.L.L, b.L.L));
  EXPECT_EQ(a.out_of_range, b.out_of_range);
  EXPECT_EQ(a.thrust_floor, b.thrust_floor);
  EXPECT_EQ(a.tilt_limit, b.tilt_limit);
}

/// The batch in lanes at the current target, lane i's samples into sinks[i].
std::vector<RunSummary> run_with_sinks(const SimSetup& setup, const Batch& b,
                                       std::vector<KeepSamples>& sinks) {
  std::vector<LaneRun> runs;
  for (std::size_t i = 0; i < b.controllers.size(); ++i)
    runs.push_back({&b.controllers[i], &b.samples[i], &sinks[i]});
  std::vector<RunSummary> out(runs.size());
  simulate_lanes(setup, runs, out);
  return out;
}

TEST(Lanes, EachLanesSinkReceivesTheScalarRunsSamples) {
  // Perturbed PC with random gains: noise in every lane, some lanes diverge (their samples
  // stop where the scalar run's do). At every target: the samples are structs the kernels
  // share with the rest of the program, so this also checks that their layout is one.
  Scenario s;
  s.plant = PlantCase::Perturbed;
  const SimSetup setup = s.setup();
  const Batch b = grid_batch(s, ControllerKind::PC, 11);
  std::vector<KeepSamples> scalar(b.controllers.size());
  for (std::size_t i = 0; i < b.controllers.size(); ++i)
    simulate(setup, b.samples[i], b.controllers[i], &scalar[i]);
  for (LaneTarget t : targets_here()) {
    set_lane_target(t);
    std::vector<KeepSamples> lanes(b.controllers.size());
    const std::vector<RunSummary> out = run_with_sinks(setup, b, lanes);
    for (std::size_t i = 0; i < out.size(); ++i) {
      SCOPED_TRACE("lane " + std::to_string(i) + ", target " + lane_target_in_use());
      EXPECT_EQ(lanes[i].announced, scalar[i].announced);
      ASSERT_EQ(lanes[i].count, scalar[i].count);
      for (std::size_t k = 0; k < scalar[i].samples.size(); ++k)
        expect_same_sample(lanes[i].samples[k], scalar[i].samples[k]);
      expect_same_sample(lanes[i].last, scalar[i].last);
    }
  }
  set_lane_target(LaneTarget::Auto);
}

TEST(Lanes, RefuseOnlyTheAdaptiveSolverWhoseStepsArePerRun) {
  Scenario s;
  EXPECT_FALSE(lanes_unsupported(s.setup()));
  s.method = IntegratorMethod::DP45;
  EXPECT_TRUE(lanes_unsupported(s.setup()));
  s = Scenario{};
  s.plant = PlantCase::Perturbed;
  s.rotor_time_constant = 0.02;
  s.measurement_delay = 0.005;
  s.turbulence_w20 = 6.0;
  EXPECT_FALSE(lanes_unsupported(s.setup())) << *lanes_unsupported(s.setup());
}

/// The perturbed plant with every effect on, each lane with its own vehicle, wind, rotor time
/// constant, delay, gust intensity and streams; gains from grid_batch (lane 3 scaled up so that
/// it diverges early).
Batch effects_batch(const Scenario& s, ControllerKind k, std::uint64_t seed) {
  const SimSetup setup = s.setup();
  Batch b = grid_batch(s, k, seed);
  const ControllerContext ctx{setup.nominal, setup.controller};
  b.controllers[3] = make_controller(k, paper_gains(k).values * 40.0, ctx);
  for (int i = 0; i < kLaneWidth; ++i) {
    PlantSample& smp = b.samples[static_cast<std::size_t>(i)];
    smp.truth = setup.nominal.scaled_mass_inertia(0.9 + 0.03 * i);
    smp.wind_I = Vec3(0.5 * (i % 4), -0.3 * i, 0.1);
    smp.rotor_time_constant = 0.01 + 0.005 * i;
    smp.rotor_time_constant_down = 0.02 + 0.003 * i;  // read by the speed lag only
    smp.measurement_delay = 0.002 * (i % 5);  // lane 0 undelayed beside delayed ones
    smp.turbulence_w20 = i == 2 ? 0.0 : 1.5 * i;
    smp.turbulence_seed = seed * 31 + static_cast<std::uint64_t>(i);
    smp.noise_variance = i == 5 ? 0.0 : 1e-6 * (1 + i % 3);
  }
  return b;
}

TEST(Lanes, EqualTheScalarPathWithRotorLagDelayTurbulenceAndNoiseInEveryLane) {
  for (ControllerKind k : kAllControllerKinds) {
    for (IntegratorMethod m : {IntegratorMethod::BS3, IntegratorMethod::RK4}) {
      Scenario s;
      s.plant = PlantCase::Perturbed;
      s.method = m;
      s.rotor_time_constant = 0.02;
      s.measurement_delay = 0.004;
      s.turbulence_w20 = 4.0;
      const SimSetup setup = s.setup();
      ASSERT_TRUE(setup.terms.rotor_lag && setup.terms.delay && setup.terms.turbulence);
      const Batch b = effects_batch(s, k, 40 + static_cast<std::uint64_t>(m));
      const std::string name = std::string(controller_kind_name(k)) +
                               (m == IntegratorMethod::RK4 ? " rk4" : " bs3");
      int diverged = 0;
      for (std::size_t i = 0; i < b.controllers.size(); ++i)
        diverged += simulate(setup, b.samples[i], b.controllers[i]).diverged ? 1 : 0;
      EXPECT_GE(diverged, 1) << name << ": the case must contain a diverging lane";
      expect_lanes_equal_scalar(setup, b, "every effect, " + name);
      for (int n : {1, 3, 5}) {  // partly filled batches: the last real lane is n - 1
        Batch part;
        part.controllers.assign(b.controllers.end() - n, b.controllers.end());
        part.samples.assign(b.samples.end() - n, b.samples.end());
        expect_lanes_equal_scalar(setup, part, "every effect, " + name + ", partial " + std::to_string(n));
      }
    }
  }
}

TEST(Lanes, EachEffectAloneEqualsTheScalarPath) {
  // One effect at a time: the rotor lag without the others (a different state size), the
  // delay alone (a ring per lane), turbulence alone (its own streams per lane), the speed lag
  // with its up and down time constants.
  for (int effect = 0; effect < 4; ++effect) {
    Scenario s;
    s.plant = PlantCase::Perturbed;
    if (effect == 0) s.rotor_time_constant = 0.03;
    if (effect == 3) {  // the speed lag, up and down (each lane its own, from effects_batch)
      s.rotor_time_constant = 0.0125;
      s.rotor_lag_state = RotorLagState::Speed;
      s.rotor_time_constant_down = 0.025;
    }
    if (effect == 1) s.measurement_delay = 0.01;
    if (effect == 2) s.turbulence_w20 = 8.0;
    const SimSetup setup = s.setup();
    Batch b = effects_batch(s, ControllerKind::SC, 90 + static_cast<std::uint64_t>(effect));
    expect_lanes_equal_scalar(setup, b, "effect " + std::to_string(effect));
  }
}

TEST(Lanes, ARunGivesTheSameSamplesAloneAndInTheLastLaneOfABatchWithEveryEffect) {
  Scenario s;
  s.plant = PlantCase::Perturbed;
  s.rotor_time_constant = 0.02;
  s.measurement_delay = 0.006;
  s.turbulence_w20 = 5.0;
  const SimSetup setup = s.setup();
  const Batch b = effects_batch(s, ControllerKind::PC, 5);
  KeepSamples alone;
  const RunSummary one = simulate(setup, b.samples.back(), b.controllers.back(), &alone);
  for (LaneTarget t : targets_here()) {
    set_lane_target(t);
    std::vector<KeepSamples> lanes(b.controllers.size());
    const std::vector<RunSummary> out = run_with_sinks(setup, b, lanes);
    SCOPED_TRACE(std::string("target ") + lane_target_in_use());
    expect_same_run(out.back(), one);
    ASSERT_EQ(lanes.back().count, alone.count);
    for (std::size_t k = 0; k < alone.samples.size(); ++k)
      expect_same_sample(lanes.back().samples[k], alone.samples[k]);
    expect_same_sample(lanes.back().last, alone.last);
  }
  set_lane_target(LaneTarget::Auto);
}

TEST(Lanes, AutoIsTheBestTargetHighwayReportsAndAMissingOneIsRefused) {
  if (!lane_target_in_build(LaneTarget::Sse4) || !lane_target_in_build(LaneTarget::Avx512))
    GTEST_SKIP() << "a -DQUADTUNE_LANE_KERNELS=native build has only the host's best kernel";
  // Highway's own switch stands in for a machine with SSE4 only.
  hwy::SetSupportedTargetsForTest(HWY_SSE4 | HWY_SSSE3);
  set_lane_target(LaneTarget::Auto);
  EXPECT_EQ(lane_target_in_use(), "sse4");
  EXPECT_EQ(lane_targets_available(), "sse4, baseline");
  const auto why = lane_target_unavailable(LaneTarget::Avx512);
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, "this machine has no avx512 (it has: sse4, baseline)");
  EXPECT_THROW(set_lane_target(LaneTarget::Avx2), std::invalid_argument);
  EXPECT_EQ(lane_target_in_use(), "sse4") << "a refused target changes nothing";
  hwy::SetSupportedTargetsForTest(0);  // back to what the machine has
  set_lane_target(LaneTarget::Auto);
  if ((hwy::SupportedTargets() & HWY_AVX3) != 0) {
    EXPECT_EQ(lane_target_in_use(), "avx512");
  }
  set_lane_target(LaneTarget::Off);
  EXPECT_FALSE(lanes_enabled());
  set_lane_target(LaneTarget::Auto);
  EXPECT_TRUE(lanes_enabled());
}

TEST(Lanes, TargetsParseAndAnUnknownOneIsRefused) {
  EXPECT_EQ(parse_lane_target("avx2"), LaneTarget::Avx2);
  EXPECT_EQ(parse_lane_target("auto"), LaneTarget::Auto);
  EXPECT_FALSE(parse_lane_target("avx1024"));
  EXPECT_FALSE(lane_target_unavailable(LaneTarget::Auto));
  EXPECT_FALSE(lane_target_unavailable(LaneTarget::Baseline));
}

}  // namespace
}  // namespace quadtune
