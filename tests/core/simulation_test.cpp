// The closed-loop simulation as docs/model.md defines it: #3-scenarios, #4-simulation and
// #5-cost.
#include <gtest/gtest.h>

#include <cmath>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/motor.hpp"
#include "core/simulation.hpp"
#include "core/time_series.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::source_path;

/// A scenario whose reference holds one set point [x, y, z, psi] for `T` seconds.
Scenario set_point_scenario(const Eigen::Vector4d& p, double T) {
  Scenario s;
  PlanSpec plan;
  Waypoint a, b;
  a.t = 0.0;
  a.pos = p;
  b.t = T;
  b.pos = p;
  plan.waypoints = {a, b};
  s.waypoints = plan;
  return s;
}

double hand_hover_power(const QuadParams& p) {
  const double w_sq = p.m * p.g / (4.0 * p.b);
  const double i = (p.d * w_sq + p.c_v * std::sqrt(w_sq)) / p.k_m;
  return 4.0 * p.R_a * i * i;
}

GainSet untuned(ControllerKind k) {
  return read_gain_set(source_path("data/gains/untuned/" + std::string(controller_kind_name(k)) + ".json"));
}

TEST(Simulation, HandComputedHoverPowerIsAbout40_6W) {
  EXPECT_NEAR(hand_hover_power(QuadParams{}), 40.64, 0.01);
  EXPECT_NEAR(hover_electrical_power(QuadParams{}), hand_hover_power(QuadParams{}), 1e-9);
}

TEST(Simulation, EveryControllerHoldsHoverExactlyWithFEqualMgAndHoverPower) {
  // Reference at the start state: the equilibrium must be exact for every gain set.
  const QuadParams p;
  for (ControllerKind k : kAllControllerKinds) {
    for (const GainSet& g : {paper_gains(k), untuned(k)}) {
      SCOPED_TRACE(std::string(controller_kind_name(k)) + " " + g.name);
      const Scenario s = set_point_scenario(Eigen::Vector4d::Zero(), 10.0);
      TimeSeries ts;
      const RunSummary r = simulate(s, g, &ts);
      ASSERT_EQ(r.status, RunStatus::Completed) << r.sentence;
      EXPECT_EQ(r.rms_pos.maxCoeff(), 0.0);
      EXPECT_EQ(r.rms_att.maxCoeff(), 0.0);
      for (const Sample& x : ts.samples()) {
        ASSERT_NEAR(x.applied.F, p.m * p.g, 1e-12);
        ASSERT_NEAR(x.applied.tau_B.norm(), 0.0, 1e-15);
        ASSERT_NEAR(x.Pe, hand_hover_power(p), 1e-9);
      }
    }
  }
}

TEST(Simulation, EveryControllerReachesASetPointWithZeroSteadyError) {
  // From the origin to an offset set point with the hand-tuned gains (the paper's gains have
  // integral poles near -0.01 rad/s and take minutes). SC runs with a thin boundary layer
  // here: with the true sign() it chatters by design and F = m g holds only on average.
  const QuadParams p;
  for (ControllerKind k : kAllControllerKinds) {
    SCOPED_TRACE(std::string(controller_kind_name(k)));
    Scenario s = set_point_scenario(Eigen::Vector4d(0.3, -0.2, 0.5, 0.1), 60.0);
    if (k == ControllerKind::SC) s.controller.sign_boundary = 0.05;
    TimeSeries ts;
    const RunSummary r = simulate(s, untuned(k), &ts);
    ASSERT_EQ(r.status, RunStatus::Completed) << r.sentence;
    const auto& v = ts.samples();
    const Sample& at10 = v[10000];
    const Sample& end = v.back();
    EXPECT_LT(end.e_pos.norm(), 1e-3);
    EXPECT_LT(end.e_pos.norm(), 0.05 * at10.e_pos.norm());
    EXPECT_LT(std::abs(end.e_att[2]), 1e-4);
    EXPECT_NEAR(end.applied.F, p.m * p.g, 1e-4);
    EXPECT_NEAR(end.Pe, hand_hover_power(p), 1e-2);
  }
}

TEST(Simulation, PcWithAPerfectModelDrivesASetPointErrorBelow1e6In20s) {
  // Position gains placing the three closed-loop poles of m s^3 + kd s^2 + kp s + ki at -2.
  GainSet g = untuned(ControllerKind::PC);
  const double m = QuadParams{}.m, a = 2.0;
  for (size_t i = 0; i < g.names.size(); ++i) {
    double& v = g.values[static_cast<Eigen::Index>(i)];
    if (g.names[i].rfind("kp_", 0) == 0) v = 3.0 * m * a * a;
    if (g.names[i].rfind("kd_", 0) == 0) v = 3.0 * m * a;
    if (g.names[i].rfind("ki_", 0) == 0) v = m * a * a * a;
  }
  const Scenario s = set_point_scenario(Eigen::Vector4d(0.5, -0.4, 0.3, 0.2), 20.0);
  TimeSeries ts;
  const RunSummary r = simulate(s, g, &ts);
  ASSERT_EQ(r.status, RunStatus::Completed);
  EXPECT_LT(ts.samples().back().e_pos.norm(), 1e-6);
  EXPECT_LT(std::abs(ts.samples().back().e_att[2]), 1e-6);
}

TEST(Simulation, AVehicleAtRestOnItsReferenceCostsExactlyTheHoverPower) {
  // Nothing moves: the tracking term and the mechanical power are zero, and the electrical
  // power is the hover power at every instant, so L(t) = Pe_hover t / Ts.
  const double T = 2.0;
  Scenario s = set_point_scenario(Eigen::Vector4d::Zero(), T);
  const RunSummary r = simulate(s, paper_gains(ControllerKind::PC));
  const double pe = hand_hover_power(s.vehicle);
  EXPECT_NEAR(r.terms.tracking, 0.0, 1e-15);
  EXPECT_NEAR(r.terms.mechanical, 0.0, 1e-12);
  EXPECT_NEAR(r.terms.electrical, pe, 1e-9);
  EXPECT_NEAR(r.terms.L, pe, 1e-9);
  const long N = std::lround(T / s.step);
  double sum = 0.0;
  for (long k = 0; k <= N; ++k) sum += std::pow(pe * k / double(N), 2);
  EXPECT_NEAR(r.L_rms, std::sqrt(sum / (N + 1)), 1e-9);
  EXPECT_NEAR(r.energy_J, pe * T, 1e-8);
  EXPECT_EQ(r.samples, N + 1);
  EXPECT_EQ(r.steps, N);

  s.cost.electrical = ElectricalTerm::AboveHover;
  EXPECT_NEAR(simulate(s, paper_gains(ControllerKind::PC)).terms.L, 0.0, 1e-9);

  s.cost.electrical = ElectricalTerm::Absolute;
  s.cost.w_electrical = 0.5;
  EXPECT_NEAR(simulate(s, paper_gains(ControllerKind::PC)).terms.L, 0.5 * pe, 1e-9);
}

TEST(Simulation, CostTermsFollowEquation54FromTheIntegrals) {
  CostOptions o;
  const CostIntegrals I{2.0, 50.0, 400.0};
  const CostTerms c = cost_terms(o, I, 10.0, 10.0, 40.0);
  EXPECT_DOUBLE_EQ(c.tracking, 0.2);
  EXPECT_DOUBLE_EQ(c.mechanical, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(c.electrical, 40.0);
  EXPECT_DOUBLE_EQ(c.L, 0.2 + std::sqrt(5.0) + 40.0);
  o.electrical = ElectricalTerm::AboveHover;
  o.w_tracking = 2.0;
  const CostTerms d = cost_terms(o, I, 5.0, 10.0, 40.0);  // halfway: hover energy 40 * 5
  EXPECT_DOUBLE_EQ(d.electrical, (400.0 - 200.0) / 10.0);
  EXPECT_DOUBLE_EQ(d.L, 0.4 + std::sqrt(5.0) + 20.0);
}

TEST(Simulation, TheTrackingTermIntegratesTimeWeightedErrorWithEveryStage) {
  // A reference 0.1 m above a vehicle that cannot move (mass huge? no: rotors off is not a
  // mode), so instead: compare the tracking term with the time series' own quadrature.
  Scenario s;
  s.task.kind = TaskKind::P2P;
  s.task.traj = TrajMode::T;
  TimeSeries ts;
  const RunSummary r = simulate(s, untuned(ControllerKind::WC), &ts);
  double trap = 0.0;
  const auto& v = ts.samples();
  for (size_t k = 1; k < v.size(); ++k)
    trap += 0.5 * (v[k].t * v[k].e_pos.norm() + v[k - 1].t * v[k - 1].e_pos.norm()) * (v[k].t - v[k - 1].t);
  EXPECT_GT(r.terms.tracking, 0.0);
  EXPECT_NEAR(r.terms.tracking, trap / r.Ts, 1e-3 * r.terms.tracking);
}

TEST(Simulation, PaperGainsCompleteBothTasksWithTReferencesInEveryCase) {
  // Bound: RMS position error per axis below 0.15 m with feed-forward and 0.25 m without
  // (the reference's derivatives then arrive as lag); attitude below 0.05 rad.
  for (ControllerKind k : kAllControllerKinds)
    for (TaskKind task : {TaskKind::P2P, TaskKind::Helix})
      for (PlantCase pc : {PlantCase::Nominal, PlantCase::Perturbed})
        for (FeedForward ff : {FeedForward::Full, FeedForward::None}) {
          Scenario s;
          s.task.kind = task;
          s.task.traj = TrajMode::T;
          s.plant = pc;
          s.feedforward = ff;
          SCOPED_TRACE(std::string(controller_kind_name(k)) + " " + std::string(task_kind_name(task)) +
                       " " + std::string(plant_case_name(pc)) + " ff " + std::string(feedforward_name(ff)));
          const RunSummary r = simulate(s, paper_gains(k));
          ASSERT_FALSE(r.diverged) << r.sentence;
          EXPECT_LT(r.rms_pos.maxCoeff(), ff == FeedForward::Full ? 0.15 : 0.25);
          EXPECT_LT(r.rms_att.maxCoeff(), 0.05);
        }
}

TEST(Simulation, UntunedGainsCompleteBothTasksWithNTReferences) {
  for (ControllerKind k : kAllControllerKinds)
    for (TaskKind task : {TaskKind::P2P, TaskKind::Helix})
      for (PlantCase pc : {PlantCase::Nominal, PlantCase::Perturbed}) {
        Scenario s;
        s.task.kind = task;
        s.task.traj = TrajMode::NT;
        s.plant = pc;
        SCOPED_TRACE(std::string(controller_kind_name(k)) + " " + std::string(task_kind_name(task)) +
                     " " + std::string(plant_case_name(pc)));
        const RunSummary r = simulate(s, untuned(k));
        ASSERT_FALSE(r.diverged) << r.sentence;
        // Steps of up to 1.4 m: the bound is looser than with trajectory design.
        EXPECT_LT(r.rms_pos.maxCoeff(), 0.5);
        EXPECT_LT(r.rms_att.maxCoeff(), 0.5);
      }
}

void expect_same(const RunSummary& a, const RunSummary& b) {
  EXPECT_EQ(a.terms.L, b.terms.L);
  EXPECT_EQ(a.L_rms, b.L_rms);
  EXPECT_EQ(a.rms_pos, b.rms_pos);
  EXPECT_EQ(a.rms_att, b.rms_att);
  EXPECT_EQ(a.peak_current, b.peak_current);
  EXPECT_EQ(a.infeasible_samples, b.infeasible_samples);
  EXPECT_EQ(a.steps, b.steps);
}

TEST(Simulation, SameScenarioAndSeedGiveBitIdenticalSummaries) {
  Scenario s;
  s.plant = PlantCase::Perturbed;
  s.seed = 42;
  const RunSummary a = simulate(s, paper_gains(ControllerKind::SC));
  const RunSummary b = simulate(s, paper_gains(ControllerKind::SC));
  expect_same(a, b);
  s.seed = 43;
  const RunSummary c = simulate(s, paper_gains(ControllerKind::SC));
  EXPECT_NE(a.terms.L, c.terms.L);
  EXPECT_NE(a.rms_pos, c.rms_pos);
}

TEST(Simulation, RecordingATimeSeriesDoesNotChangeTheScore) {
  Scenario s;
  s.plant = PlantCase::Perturbed;
  TimeSeries ts;
  const RunSummary a = simulate(s, paper_gains(ControllerKind::PC), &ts);
  const RunSummary b = simulate(s, paper_gains(ControllerKind::PC));
  expect_same(a, b);
  EXPECT_EQ(static_cast<long>(ts.samples().size()), a.samples);
  EXPECT_EQ(ts.samples().back().L.L, a.terms.L);
}

TEST(Simulation, NominalRunsHaveNoNoiseAndDoNotDependOnTheSeed) {
  Scenario s;
  s.seed = 1;
  const RunSummary a = simulate(s, paper_gains(ControllerKind::MC));
  s.seed = 2;
  expect_same(a, simulate(s, paper_gains(ControllerKind::MC)));
}

TEST(Simulation, AnUnstableGainSetDivergesEarlyWithTheFinitePenalty) {
  // PC with almost no attitude damping and a huge attitude gain: it tips over quickly.
  GainSet g = paper_gains(ControllerKind::PC);
  for (size_t i = 0; i < g.names.size(); ++i) {
    if (g.names[i].rfind("kp_", 0) == 0) g.values[static_cast<Eigen::Index>(i)] = 2000.0;
    if (g.names[i].rfind("kd_", 0) == 0) g.values[static_cast<Eigen::Index>(i)] = 0.0;
  }
  Scenario s;
  const RunSummary r = simulate(s, g);
  ASSERT_TRUE(r.diverged);
  EXPECT_LT(r.t_end, r.Ts);
  EXPECT_LT(r.steps, std::lround(r.Ts / s.step));
  EXPECT_DOUBLE_EQ(r.terms.L, 1e6 * (2.0 - r.t_end / r.Ts));
  EXPECT_DOUBLE_EQ(r.objective, r.terms.L);
  EXPECT_TRUE(std::isfinite(r.L_rms));
}

TEST(Simulation, TheThreeIntegratorsAgreeOnTheCost) {
  Scenario s;
  const GainSet g = paper_gains(ControllerKind::PC);
  const double bs3 = simulate(s, g).terms.L;
  s.method = IntegratorMethod::RK4;
  const double rk4 = simulate(s, g).terms.L;
  s.method = IntegratorMethod::DP45;
  const RunSummary dp = simulate(s, g);
  ASSERT_EQ(dp.status, RunStatus::Completed) << dp.sentence;
  EXPECT_NEAR(bs3, rk4, 1e-6 * bs3);
  EXPECT_NEAR(dp.terms.L, rk4, 1e-6 * bs3);
}

TEST(Simulation, ClippedActuatorsReceiveWhatTheRotorsCanGive) {
  // Yaw steps without shaping ask for more than the rotors can give for a few samples.
  Scenario s;
  s.task.yaw = YawMode::Steps;
  s.feedforward = FeedForward::None;
  const RunSummary ideal = simulate(s, paper_gains(ControllerKind::PC));
  EXPECT_GT(ideal.infeasible_samples, 0);
  EXPECT_EQ(ideal.clipped_samples, 0);
  s.actuator = ActuatorMode::Clipped;
  const RunSummary clipped = simulate(s, paper_gains(ControllerKind::PC));
  EXPECT_GT(clipped.clipped_samples, 0);
  EXPECT_NE(clipped.terms.L, ideal.terms.L);
}

TEST(Simulation, AnInvalidScenarioIsRejectedBeforeTheLoop) {
  Scenario s;
  s.step = -1.0;
  EXPECT_THROW(simulate(s, paper_gains(ControllerKind::PC)), std::invalid_argument);
  try {
    simulate(s, paper_gains(ControllerKind::PC));
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "simulation.step = -1: must be in (0, 0.1]");
  }
}

TEST(Simulation, TheTimeSeriesCsvHasOneRowPerSampleAndTheNamedColumns) {
  testing::TempDir dir("csv");
  const Scenario s = set_point_scenario(Eigen::Vector4d(0.1, 0, 0.1, 0), 1.0);
  TimeSeries ts;
  simulate(s, paper_gains(ControllerKind::PC), &ts);
  write_time_series_csv(dir / "run.csv", ts.samples());
  std::istringstream in(testing::read_file(dir / "run.csv"));
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,x,y,z,", 0), 0u);
  for (const char* col : {"phi_d", "e_psi", "F", "w4", "i1", "Pm", "Pe", "L"})
    EXPECT_NE(header.find(std::string(",") + col + ","), std::string::npos) << col;
  long rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 1001);
}

}  // namespace
}  // namespace quadtune
