// The effects the paper's plant lacks (issue 12; docs/model.md): rotor lag, measurement
// delay, Dryden turbulence through the drag model, initial-state offsets. Each is off by
// default and then leaves a run exactly as it was; each, switched on, does what its section
// of docs/model.md says.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/controllers/any_controller.hpp"
#include "core/gain_set.hpp"
#include "core/integrators/bs3.hpp"
#include "core/rotor_lag.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "same_run.hpp"

namespace quadtune {
namespace {

using testing::expect_same_run;
void expect_same(const RunSummary& a, const RunSummary& b) { expect_same_run(a, b); }

const ControllerKind kAll[] = {ControllerKind::PC, ControllerKind::WC, ControllerKind::MC,
                               ControllerKind::SC};

struct Case {
  SimSetup setup;
  PlantSample sample;
  AnyController controller;
  RunSummary go(SampleSink* sink = nullptr) const {
    return simulate(setup, sample, controller, sink);
  }
};

Case run_of(const Scenario& s, ControllerKind k) {
  const SimSetup setup = s.setup();
  return Case{setup, s.sample(),
             make_controller(paper_gains(k), ControllerContext{setup.nominal, setup.controller})};
}

Scenario perturbed_p2p() {
  Scenario s;
  s.plant = PlantCase::Perturbed;
  s.seed = 3;
  return s;
}

/// Keeps every grid sample.
class Recorder final : public SampleSink {
 public:
  void begin(long n) override { samples.reserve(static_cast<std::size_t>(n)); }
  void record(const Sample& s) override { samples.push_back(s); }
  std::vector<Sample> samples;
};

// ---------------------------------------------------------------------------------------------
// Off is today's run.

TEST(EffectsOff, MagnitudesInTheSampleWithTheirTermsOffChangeNothing) {
  for (ControllerKind k : kAll) {
    for (PlantCase p : {PlantCase::Nominal, PlantCase::Perturbed}) {
      Scenario s;
      s.plant = p;
      s.seed = 5;
      const Case today = run_of(s, k);
      Case r = today;
      ASSERT_FALSE(r.setup.terms.rotor_lag || r.setup.terms.delay || r.setup.terms.turbulence);
      r.sample.rotor_time_constant = 0.05;
      r.sample.measurement_delay = 0.02;
      r.sample.turbulence_w20 = 10.0;
      r.sample.turbulence_seed = 99;
      expect_same(r.go(), today.go());
    }
  }
}

TEST(EffectsOff, ZeroOffsetsAndTheDefaultScenarioFieldsAreTheScenarioOfToday) {
  Scenario s = perturbed_p2p();
  const PlantSample p = s.sample();
  EXPECT_EQ(p.rotor_time_constant, 0.0);
  EXPECT_EQ(p.measurement_delay, 0.0);
  EXPECT_EQ(p.turbulence_w20, 0.0);
  EXPECT_EQ(p.turbulence_seed, s.seed);  // unset: the scenario's seed
  EXPECT_TRUE(p.initial_position_offset.isZero(0.0));
  EXPECT_TRUE(p.initial_attitude_offset.isZero(0.0));
  const DisturbanceTerms t = s.terms();
  EXPECT_FALSE(t.rotor_lag);
  EXPECT_FALSE(t.delay);
  EXPECT_FALSE(t.turbulence);
}

// ---------------------------------------------------------------------------------------------
// Rotor lag.

TEST(RotorLag, AStepInTheCommandReaches63PercentAtTau) {
  // The lag's own equation, integrated by the simulation's integrator at the simulation's
  // step: from hover to 1.5 x hover w^2 on every rotor, held.
  const QuadParams p;
  const double hover = p.m * p.g / (4.0 * p.b);
  const double tau = 0.03, h = 1e-3;
  Wrench cmd;
  cmd.F = 1.5 * p.m * p.g;
  const ActuatorOutput act = actuate(p, ActuatorMode::Ideal, cmd);
  const Vec4 target = rotor_lag_target(p, ActuatorMode::Ideal, cmd, act);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(target[k], 1.5 * hover, 1e-9 * hover);
  using S = StateVec<4>;
  auto f = [&](double, const S& x) -> S { return rotor_lag_rate(target, x, 1.0 / tau); };
  S x = S::Constant(hover);
  const long n = std::lround(tau / h);
  for (long i = 0; i < n; ++i) x = bs3_step(f, i * h, h, x);
  const double reached = (x[0] - hover) / (target[0] - hover);
  EXPECT_NEAR(reached, 1.0 - std::exp(-1.0), 1e-6);  // 63.2 %
  for (long i = n; i < 5 * n; ++i) x = bs3_step(f, i * h, h, x);
  EXPECT_NEAR((x[0] - hover) / (target[0] - hover), 1.0 - std::exp(-5.0), 1e-6);
}

TEST(RotorLag, TheLaggedRotorsGiveTheWrenchAndTheSpeeds) {
  const QuadParams p;
  const double wmax2 = p.w_max * p.w_max;
  const Vec4 lagged(-100.0, 0.5 * wmax2, 1.2 * wmax2, 0.25 * wmax2);
  ActuatorOutput ideal, clipped;
  apply_rotor_lag(p, ActuatorMode::Ideal, lagged, ideal);
  apply_rotor_lag(p, ActuatorMode::Clipped, lagged, clipped);
  const Vec4 clip(0.0, 0.5 * wmax2, wmax2, 0.25 * wmax2);
  EXPECT_EQ(ideal.w_sq, clip);  // the power model and the gyroscopic torque see real rotors
  EXPECT_DOUBLE_EQ(ideal.w[3], 0.5 * p.w_max);
  EXPECT_DOUBLE_EQ(ideal.applied.F, mix(p, lagged).F);   // ideal: the lagged command itself
  EXPECT_DOUBLE_EQ(clipped.applied.F, mix(p, clip).F);   // clipped: what the rotors give
}

TEST(RotorLag, TheRecordedRotorsFollowTheCommandWithTheLag) {
  // In the closed loop: the rotors start at the first command, and then trail it.
  Scenario s;
  s.rotor_time_constant = 0.02;  // PC at the paper's gains diverges from about 0.05 s
  Case r = run_of(s, ControllerKind::PC);
  ASSERT_TRUE(r.setup.terms.rotor_lag);
  Recorder rec;
  const RunSummary sum = r.go(&rec);
  ASSERT_FALSE(sum.diverged) << sum.sentence;
  const QuadParams& p = r.sample.truth;
  const Sample& first = rec.samples.front();
  EXPECT_NEAR(first.applied.F, first.command.F, 1e-9 * first.command.F);
  // Somewhere the command moves fast; the applied thrust is not the command there.
  double max_gap = 0.0;
  for (const Sample& smp : rec.samples)
    max_gap = std::max(max_gap, std::abs(smp.applied.F - smp.command.F));
  EXPECT_GT(max_gap, 1e-3);
  // The recorded speeds are those of the applied wrench (nothing clips in this run).
  const Sample& mid = rec.samples[rec.samples.size() / 2];
  Vec4 w_sq = mid.w.cwiseAbs2();
  EXPECT_NEAR(mix(p, w_sq).F, mid.applied.F, 1e-9 * mid.applied.F);
}

TEST(RotorLag, ASmallTimeConstantConvergesToTheInstantRotors) {
  for (ControllerKind k : {ControllerKind::PC, ControllerKind::MC}) {
    Scenario s;
    s.step = 2.5e-4;
    const RunSummary instant = run_of(s, k).go();
    double last = 1e300;
    for (double tau : {0.016, 0.004, 0.001, 2.5e-4}) {
      s.rotor_time_constant = tau;
      const RunSummary lag = run_of(s, k).go();
      ASSERT_FALSE(lag.diverged) << tau;
      const double d = std::abs(lag.terms.L - instant.terms.L) / instant.terms.L;
      EXPECT_LT(d, last) << "tau = " << tau;
      last = d;
      // The difference shrinks about linearly with tau.
      EXPECT_LT(d, 2.0 * tau) << "tau = " << tau;
    }
    EXPECT_LT(last, 1e-3);
  }
}

TEST(RotorLag, AddsFourStatesAfterTheCostIntegrals) {
  EXPECT_EQ(sim_index::rotor_w_sq, sim_index::cost_pe + 1);
  EXPECT_EQ(sim_index::size_rotor_lag, sim_index::size + 4);
}

TEST(RotorLag, ALagFasterThanTheStepIsRefused) {
  Scenario s;
  s.rotor_time_constant = 5e-4;
  const auto e = s.validate();
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("scenarios.rotor_time_constant"), std::string::npos) << *e;
  SimSetup setup = Scenario{}.setup();
  setup.terms.rotor_lag = true;
  PlantSample p;
  p.rotor_time_constant = 0.0;
  const auto e2 = setup.validate_sample(p);
  ASSERT_TRUE(e2);
  EXPECT_NE(e2->find("sample.rotor_time_constant"), std::string::npos) << *e2;
}

// ---------------------------------------------------------------------------------------------
// The speed lag: w itself lags, faster up than down.

TEST(RotorSpeedLag, SpeedsUpWithTauUpAndSlowsDownWithTauDown) {
  const double tau_up = 0.0125, tau_down = 0.025, h = 1e-4;
  using S = StateVec<4>;
  const Vec4 target(800.0, 800.0, 200.0, 200.0);  // rotors 0, 1 speed up from 500; 2, 3 slow down
  auto f = [&](double, const S& x) -> S {
    return rotor_speed_lag_rate(target, Vec4(x), 1.0 / tau_up, 1.0 / tau_down);
  };
  S x = S::Constant(500.0);
  for (long i = 0; i < std::lround(tau_up / h); ++i) x = bs3_step(f, i * h, h, x);
  EXPECT_NEAR((x[0] - 500.0) / 300.0, 1.0 - std::exp(-1.0), 1e-6);  // 63 % after tau_up
  x = S::Constant(500.0);
  for (long i = 0; i < std::lround(tau_down / h); ++i) x = bs3_step(f, i * h, h, x);
  EXPECT_NEAR((500.0 - x[2]) / 300.0, 1.0 - std::exp(-1.0), 1e-6);  // 63 % after tau_down
  // At the target the rate is zero from both sides: a continuous right-hand side.
  const Vec4 at = rotor_speed_lag_rate(target, target, 1.0 / tau_up, 1.0 / tau_down);
  EXPECT_EQ(at, Vec4::Zero());
}

TEST(RotorSpeedLag, TargetsTheSpeedsOfTheCommandAndAppliesTheLaggedSpeeds) {
  const QuadParams p;
  EXPECT_EQ(rotor_speed_target(Vec4(-5.0, 0.0, 4.0, 9.0)), Vec4(0.0, 0.0, 2.0, 3.0));
  const Vec4 lagged(-1.0, 0.5 * p.w_max, 1.2 * p.w_max, 0.25 * p.w_max);
  ActuatorOutput ideal, clipped;
  apply_rotor_speed_lag(p, ActuatorMode::Ideal, lagged, ideal);
  apply_rotor_speed_lag(p, ActuatorMode::Clipped, lagged, clipped);
  EXPECT_EQ(ideal.w, Vec4(0.0, 0.5 * p.w_max, 1.2 * p.w_max, 0.25 * p.w_max));
  EXPECT_EQ(clipped.w, Vec4(0.0, 0.5 * p.w_max, p.w_max, 0.25 * p.w_max));
  EXPECT_EQ(clipped.w_sq, clipped.w.cwiseAbs2());
  EXPECT_DOUBLE_EQ(clipped.applied.F, mix(p, clipped.w_sq).F);
}

TEST(RotorSpeedLag, InTheClosedLoopEqualTimeConstantsTrackLikeTheSquaredSpeedLag) {
  // About an operating point the two forms agree to first order; a slower down constant
  // changes the run.
  Scenario s;
  s.rotor_time_constant = 0.01;
  const RunSummary squared = run_of(s, ControllerKind::PC).go();
  s.rotor_lag_state = RotorLagState::Speed;
  const Case r = run_of(s, ControllerKind::PC);
  ASSERT_EQ(r.setup.terms.rotor_lag_state, RotorLagState::Speed);
  const RunSummary speed = r.go();
  ASSERT_FALSE(speed.diverged) << speed.sentence;
  EXPECT_NEAR(speed.terms.L, squared.terms.L, 0.02 * squared.terms.L);
  EXPECT_NE(speed.terms.L, squared.terms.L);
  s.rotor_time_constant_down = 0.03;
  const RunSummary slow_down = run_of(s, ControllerKind::PC).go();
  ASSERT_FALSE(slow_down.diverged) << slow_down.sentence;
  EXPECT_GT(slow_down.rms_pos.norm(), speed.rms_pos.norm());
}

TEST(RotorSpeedLag, TheDownConstantNeedsTheSpeedLagAndAStepItCanFollow) {
  Scenario s;
  s.rotor_time_constant = 0.02;
  s.rotor_time_constant_down = 0.03;  // squared-speed lag: the key means nothing there
  auto e = s.validate();
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("rotor_time_constant_down"), std::string::npos) << *e;
  s.rotor_lag_state = RotorLagState::Speed;
  EXPECT_FALSE(s.validate()) << *s.validate();
  s.rotor_time_constant_down = 2e-4;
  e = s.validate();
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("rotor_time_constant_down"), std::string::npos) << *e;
}

// ---------------------------------------------------------------------------------------------
// Measurement delay.

TEST(Delay, TheControllerSeesTheGridSampleDOverHStepsBack) {
  // The paper's WC gains lose stability beyond about 1.1 ms of delay (PC about 4 ms): a
  // 0.25 ms step and 1.05 ms, which rounds to D = 4 steps, keeps every controller flying.
  for (ControllerKind k : kAll) {
    Scenario s;
    s.step = 2.5e-4;
    s.measurement_delay = 1.05e-3;
    Case r = run_of(s, k);
    ASSERT_TRUE(r.setup.terms.delay);
    const long D = r.setup.delay_steps(r.sample);
    EXPECT_EQ(D, 4);
    Recorder rec;
    ASSERT_FALSE(r.go(&rec).diverged) << controller_kind_label(k);
    const auto& v = rec.samples;
    ASSERT_EQ(v.size(), 100001u);
    for (std::size_t i = 0; i < v.size(); i += 97) {
      const Sample& seen_from = v[i < 4 ? 0 : i - 4];  // held at the start before that
      EXPECT_EQ(v[i].y.r_I, seen_from.x.r_I) << i;
      EXPECT_EQ(v[i].y.v_I, seen_from.x.v_I) << i;
      EXPECT_EQ(v[i].y.eta, seen_from.x.eta) << i;
      EXPECT_EQ(v[i].y.zeta_B, seen_from.x.zeta_B) << i;
    }
    // The first samples all see the start; then the measurement moves.
    for (std::size_t i = 0; i <= 4; ++i) EXPECT_EQ(v[i].y.zeta_B, v[0].x.zeta_B);
    EXPECT_NE(v[5].y.zeta_B, v[0].x.zeta_B);
  }
}

TEST(Delay, NoiseIsAddedToTheDelayedSample) {
  Scenario s = perturbed_p2p();
  s.measurement_delay = 0.002;
  Case r = run_of(s, ControllerKind::PC);
  Recorder rec;
  ASSERT_FALSE(r.go(&rec).diverged);
  const auto& v = rec.samples;
  const Vec3 n = v[1000].y.r_I - v[998].x.r_I;
  EXPECT_GT(n.norm(), 0.0);
  EXPECT_LT(n.norm(), 0.01);  // sd 1e-3 per channel
}

TEST(Delay, ALargerDelayDegradesTracking) {
  for (ControllerKind k : {ControllerKind::PC, ControllerKind::MC, ControllerKind::SC}) {
    Scenario s;
    s.step = 2.5e-4;
    double last = run_of(s, k).go().terms.tracking;
    for (double d : {2.5e-4, 5e-4, 1e-3, 2e-3}) {
      s.measurement_delay = d;
      const RunSummary sum = run_of(s, k).go();
      ASSERT_FALSE(sum.diverged) << controller_kind_label(k) << " delay " << d;
      EXPECT_GT(sum.terms.tracking, last) << controller_kind_label(k) << " delay " << d;
      last = sum.terms.tracking;
    }
  }
  // WC's slow position loop hardly notices a millisecond, but its fast attitude loop loses
  // its margin: with 2 ms it diverges where it flew.
  Scenario w;
  w.step = 2.5e-4;
  EXPECT_FALSE(run_of(w, ControllerKind::WC).go().diverged);
  w.measurement_delay = 2e-3;
  EXPECT_TRUE(run_of(w, ControllerKind::WC).go().diverged);
}

TEST(Delay, MoreThanTheMaximumIsRefused) {
  Scenario s;
  s.measurement_delay = 0.2;
  const auto e = s.validate();
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("scenarios.measurement_delay"), std::string::npos) << *e;
  PlantSample p;
  p.measurement_delay = -1e-3;
  ASSERT_TRUE(p.validate());
  EXPECT_NE(p.validate()->find("sample.measurement_delay"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Dryden turbulence.

Scenario turbulent() {
  Scenario s = perturbed_p2p();
  s.wind_I = Vec3(2.0, 1.0, 0.0);
  s.turbulence_w20 = 8.0;
  return s;
}

TEST(Turbulence, TheSameSeedGivesTheSameRunAnotherSeedAnother) {
  Scenario s = turbulent();
  s.turbulence_seed = 11;
  const RunSummary a = run_of(s, ControllerKind::PC).go();
  const RunSummary b = run_of(s, ControllerKind::PC).go();
  expect_same(a, b);
  s.turbulence_seed = 12;
  const RunSummary c = run_of(s, ControllerKind::PC).go();
  EXPECT_NE(a.terms.L, c.terms.L);
  EXPECT_NE(a.rms_pos, c.rms_pos);
  // The gust stream is not the noise stream: the noise seed alone changes the run too.
  Scenario t = turbulent();
  t.turbulence_seed = 11;
  t.seed = 4;
  EXPECT_NE(run_of(t, ControllerKind::PC).go().terms.L, a.terms.L);
}

TEST(Turbulence, GustsMakeTrackingWorse) {
  Scenario calm = turbulent();
  calm.turbulence_w20 = 0.0;
  const RunSummary c = run_of(calm, ControllerKind::PC).go();
  const RunSummary g = run_of(turbulent(), ControllerKind::PC).go();
  EXPECT_GT(g.rms_pos.norm(), c.rms_pos.norm());
}

TEST(Turbulence, W20ZeroIsTodaysRun) {
  for (ControllerKind k : kAll) {
    Scenario s = turbulent();
    s.turbulence_w20 = 0.0;
    const Case today = run_of(s, k);
    Case r = today;
    r.setup.terms.turbulence = true;  // the term on, with no intensity: zero gusts
    ASSERT_FALSE(r.setup.validate_sample(r.sample));
    expect_same(r.go(), today.go());
  }
}

TEST(Turbulence, NeedsDrag) {
  Scenario s;
  s.turbulence_w20 = 5.0;
  const auto e = s.validate();
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("scenarios.turbulence"), std::string::npos) << *e;
  EXPECT_NE(e->find("drag"), std::string::npos) << *e;
  s.drag = true;
  EXPECT_FALSE(s.validate()) << *s.validate();
  SimSetup setup = Scenario{}.setup();
  setup.terms.turbulence = true;
  ASSERT_TRUE(setup.validate());
  EXPECT_NE(setup.validate()->find("turbulence"), std::string::npos);
}

TEST(Turbulence, TheModelFollowsTheMeanWind) {
  PlantSample p;
  p.wind_I = Vec3(0.0, 3.0, 4.0);
  p.turbulence_w20 = 7.0;
  p.turbulence_seed = 5;
  const DrydenOptions o = p.turbulence_options(1e-3);
  EXPECT_EQ(o.w20, 7.0);
  EXPECT_EQ(o.seed, 5u);
  EXPECT_EQ(o.dt, 1e-3);
  EXPECT_DOUBLE_EQ(o.airspeed, 5.0);
  EXPECT_DOUBLE_EQ(o.heading, kPi / 2);
  EXPECT_FALSE(o.validate());
}

// ---------------------------------------------------------------------------------------------
// Initial-state offsets.

TEST(Offsets, TheRunStartsWhereAsked) {
  for (ControllerKind k : kAll) {
    Scenario s;
    s.initial_position_offset = Vec3(0.3, -0.2, 0.5);
    s.initial_attitude_offset = Vec3(0.1, -0.05, 0.2);
    Case r = run_of(s, k);
    Recorder rec;
    const RunSummary sum = r.go(&rec);
    ASSERT_FALSE(sum.diverged) << controller_kind_label(k) << ": " << sum.sentence;
    EXPECT_EQ(rec.samples.front().x.r_I, s.initial_position_offset);
    EXPECT_EQ(rec.samples.front().x.eta, s.initial_attitude_offset);
    EXPECT_TRUE(rec.samples.front().x.v_I.isZero(0.0));
    EXPECT_TRUE(rec.samples.front().x.zeta_B.isZero(0.0));
    // and recovers: the last error is small again
    EXPECT_LT(rec.samples.back().e_pos.norm(), 0.05) << controller_kind_label(k);
  }
}

TEST(Offsets, AStartTiltedPastPiOverTwoIsRefused) {
  Scenario s;
  s.initial_attitude_offset = Vec3(1.6, 0.0, 0.0);
  ASSERT_TRUE(s.validate());
  EXPECT_NE(s.validate()->find("initial_attitude_offset"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// All at once, with every integrator.

TEST(AllEffects, RunWithEveryIntegratorAndAgree) {
  Scenario s = turbulent();
  // Lag and delay add their phase losses: 10 ms and 2 ms together already unsettle PC.
  s.rotor_time_constant = 0.005;
  s.measurement_delay = 0.001;
  s.initial_position_offset = Vec3(0.1, 0.0, 0.0);
  s.noise.enabled = false;  // DP45's steps then see the same held inputs as the fixed steps
  std::vector<double> L;
  for (IntegratorMethod m : {IntegratorMethod::BS3, IntegratorMethod::RK4, IntegratorMethod::DP45}) {
    s.method = m;
    const RunSummary sum = run_of(s, ControllerKind::PC).go();
    ASSERT_FALSE(sum.diverged) << sum.sentence;
    L.push_back(sum.terms.L);
  }
  EXPECT_NEAR(L[0], L[2], 1e-5 * L[2]);
  EXPECT_NEAR(L[1], L[2], 1e-5 * L[2]);
}

}  // namespace
}  // namespace quadtune
