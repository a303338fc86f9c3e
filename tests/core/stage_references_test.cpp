// The shared table of stage references (core/stage_references.hpp) holds exactly what the
// closed loop would evaluate at each solver stage, so a run that reads it is the run that does
// not, bit for bit, on the scalar path and in lanes.
#include "core/stage_references.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/controllers/any_controller.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/simulation.hpp"
#include "tests/support/same_run.hpp"

namespace quadtune {
namespace {

using quadtune::testing::expect_same_run;

bool same_bits(const Reference& a, const Reference& b) {
  return std::memcmp(a.pos.data(), b.pos.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.vel.data(), b.vel.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.acc.data(), b.acc.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.jerk.data(), b.jerk.data(), 3 * sizeof(double)) == 0 &&
         a.psi == b.psi && a.psi_dot == b.psi_dot && a.psi_ddot == b.psi_ddot &&
         a.psi_dddot == b.psi_dddot;
}

TEST(StageReferences, HoldTheReferenceAtTheIntegratorsStageTimes) {
  Scenario sc;
  sc.task.kind = TaskKind::Helix;
  for (IntegratorMethod m : {IntegratorMethod::BS3, IntegratorMethod::RK4}) {
    sc.method = m;
    const SimSetup s = sc.setup();
    const auto table = StageReferences::sample(s);
    ASSERT_TRUE(table);
    EXPECT_TRUE(table->fits(s));
    const double h = s.step;
    const long N = std::lround(s.reference->duration() / h);
    for (long k : {0L, 1L, 777L, N / 2, N - 1, N}) {
      const double t = static_cast<double>(k) * h;
      EXPECT_TRUE(same_bits(table->grid(k), s.reference->at(t))) << k;
      if (m == IntegratorMethod::BS3) {
        EXPECT_TRUE(same_bits(table->stage(k, 0), s.reference->at(t + 0.5 * h))) << k;
        EXPECT_TRUE(same_bits(table->stage(k, 1), s.reference->at(t + 0.75 * h))) << k;
      } else {
        const double half = 0.5 * h;
        EXPECT_TRUE(same_bits(table->stage(k, 0), s.reference->at(t + half))) << k;
        EXPECT_TRUE(same_bits(table->stage(k, 1), s.reference->at(t + half))) << k;
        EXPECT_TRUE(same_bits(table->stage(k, 2), s.reference->at(t + h))) << k;
      }
    }
  }
}

TEST(StageReferences, FeedForwardOffZeroesTheDerivativesAsTheLoopDoes) {
  Scenario sc;
  sc.feedforward = FeedForward::None;
  const SimSetup s = sc.setup();
  const auto table = StageReferences::sample(s);
  const Reference& r = table->stage(5000, 0);
  EXPECT_EQ(r.pos, s.reference->at(5000 * s.step + 0.5 * s.step).pos);
  EXPECT_EQ(r.vel, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.jerk, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.psi_dot, 0.0);
}

TEST(StageReferences, NoneForDp45AndATableFitsOnlyItsOwnKindOfRun) {
  Scenario sc;
  sc.method = IntegratorMethod::DP45;
  EXPECT_FALSE(StageReferences::sample(sc.setup()));
  sc.method = IntegratorMethod::BS3;
  const SimSetup s = sc.setup();
  const auto table = StageReferences::sample(s);
  SimSetup other = s;
  other.step = 2e-3;
  EXPECT_FALSE(table->fits(other));
  other = s;
  other.method = IntegratorMethod::RK4;
  EXPECT_FALSE(table->fits(other));
  other = sc.setup();  // another reference object, even if equal
  EXPECT_FALSE(table->fits(other));
}

TEST(StageReferences, RunsReadingTheTableAreTheRunsThatDoNot) {
  for (IntegratorMethod m : {IntegratorMethod::BS3, IntegratorMethod::RK4}) {
    for (PlantCase plant : {PlantCase::Nominal, PlantCase::Perturbed}) {
      Scenario sc;
      sc.method = m;
      sc.plant = plant;
      const SimSetup plain = sc.setup();
      SimSetup shared = plain;
      shared.stage_references = StageReferences::sample(shared);
      std::vector<AnyController> controllers;
      std::vector<PlantSample> samples;
      std::vector<LaneRun> runs;
      for (ControllerKind k : kAllControllerKinds) {
        controllers.push_back(
            make_controller(paper_gains(k), ControllerContext{plain.nominal, plain.controller}));
      }
      for (std::size_t i = 0; i < controllers.size(); ++i) {
        SCOPED_TRACE(std::string(controller_kind_name(kind_of(controllers[i]))) + ", " +
                     std::string(integrator_name(m)));
        expect_same_run(simulate(shared, sc.sample(), controllers[i]),
                        simulate(plain, sc.sample(), controllers[i]));
      }
      // In lanes too: PC in a batch of two, one of them with another noise seed.
      PlantSample a = sc.sample(), b = sc.sample();
      b.noise_seed = 9;
      const LaneRun two[2] = {{&controllers[0], &a}, {&controllers[0], &b}};
      std::vector<RunSummary> out(2);
      simulate_lanes(shared, two, out);
      expect_same_run(out[0], simulate(plain, a, controllers[0]));
      expect_same_run(out[1], simulate(plain, b, controllers[0]));
    }
  }
}

}  // namespace
}  // namespace quadtune
