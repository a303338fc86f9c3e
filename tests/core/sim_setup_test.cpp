// The split of a run into what a batch shares (SimSetup) and what one run draws (PlantSample):
// the plant preset's terms can each be switched alone, nothing a user sets is dropped, and the
// split path is the scenario path, bit for bit.
#include <gtest/gtest.h>

#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "same_run.hpp"

namespace quadtune {
namespace {

void expect_same(const RunSummary& a, const RunSummary& b) { testing::expect_same_run(a, b); }

Scenario short_p2p() {
  Scenario s;
  s.task.kind = TaskKind::P2P;
  s.task.traj = TrajMode::T;
  return s;
}

TEST(DisturbanceTerms, ThePlantPresetSwitchesAllThreeAndEachCanBeOverridden) {
  Scenario s;
  EXPECT_FALSE(s.terms().drag);
  EXPECT_FALSE(s.terms().gyroscopic);
  EXPECT_FALSE(s.terms().noise);
  s.plant = PlantCase::Perturbed;
  EXPECT_TRUE(s.terms().drag);
  EXPECT_TRUE(s.terms().gyroscopic);
  EXPECT_TRUE(s.terms().noise);
  s.noise.enabled = false;  // heavier, drag and gyro, but no noise
  EXPECT_FALSE(s.terms().noise);
  EXPECT_TRUE(s.terms().drag);
  s.noise.enabled = true;
  s.noise.variance = 0.0;  // a zero level is no noise
  EXPECT_FALSE(s.terms().noise);
  Scenario n;
  n.drag = true;  // drag (and so wind) on the nominal plant
  EXPECT_TRUE(n.terms().drag);
  EXPECT_FALSE(n.terms().gyroscopic);
}

TEST(Scenario, RefusesWindWhereThereIsNoDragToCarryIt) {
  Scenario s = short_p2p();
  s.wind_I = Vec3(1.0, 0.0, 0.0);
  const auto e = s.validate();
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("drag"), std::string::npos) << *e;
  s.drag = true;
  EXPECT_FALSE(s.validate().has_value());
}

TEST(Simulate, TheSetupAndSamplePathIsTheScenarioPathBitForBit) {
  for (PlantCase p : {PlantCase::Nominal, PlantCase::Perturbed}) {
    for (ControllerKind k : {ControllerKind::PC, ControllerKind::WC, ControllerKind::MC, ControllerKind::SC}) {
      Scenario s = short_p2p();
      s.plant = p;
      s.seed = 7;
      const GainSet g = paper_gains(k);
      const RunSummary a = simulate(s, g);
      const SimSetup setup = s.setup();
      const AnyController c = make_controller(g, ControllerContext{setup.nominal, setup.controller});
      const RunSummary b = simulate(setup, s.sample(), c);
      SCOPED_TRACE(std::string(controller_kind_name(k)) + " " + std::string(plant_case_name(p)));
      expect_same(a, b);
    }
  }
}

TEST(Simulate, OneSetupServesManySamplesAndEachSampleIsItsOwnWorld) {
  Scenario s = short_p2p();
  s.plant = PlantCase::Perturbed;
  const SimSetup setup = s.setup();
  const GainSet g = paper_gains(ControllerKind::PC);
  const AnyController c = make_controller(g, ControllerContext{setup.nominal, setup.controller});

  PlantSample heavy = s.sample();
  PlantSample light = s.sample();
  light.truth = s.vehicle;  // nominal mass and inertia, same noise stream
  const RunSummary rh = simulate(setup, heavy, c);
  const RunSummary rl = simulate(setup, light, c);
  EXPECT_NE(rh.terms.L, rl.terms.L);
  // The same sample again through the same setup: the setup holds no state of a run.
  expect_same(rh, simulate(setup, heavy, c));

  // The scenario with the lighter truth spelt out gives the same run.
  Scenario s2 = s;
  s2.perturbation_factor = 1.0;
  expect_same(rl, simulate(s2, g));
}

TEST(Simulate, WindOnTheNominalPlantActsThroughDrag) {
  Scenario calm = short_p2p();
  calm.drag = true;
  Scenario windy = calm;
  windy.wind_I = Vec3(2.0, 0.0, 0.0);
  const GainSet g = paper_gains(ControllerKind::PC);
  const RunSummary a = simulate(calm, g), b = simulate(windy, g);
  EXPECT_FALSE(a.diverged);
  EXPECT_FALSE(b.diverged);
  EXPECT_GT(b.terms.L, a.terms.L);  // holding position against the wind costs power
}

TEST(FailurePenalty, IsTheEarliestDivergence) {
  DivergenceOptions o;
  EXPECT_EQ(failure_penalty(o), divergence_penalty(o, 0.0, 25.0));
  EXPECT_GT(failure_penalty(o), divergence_penalty(o, 1e-3, 25.0));
}

}  // namespace
}  // namespace quadtune
