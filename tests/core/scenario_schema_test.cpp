// The Scenario tables' schemas (core/scenario_schema.hpp) as the one source of a scenario's
// rules and of its JSON record: each violation says the job-file table its key lives in, and
// scenario_to_json writes the fields the schemas mark, under the names earlier records used.
#include "core/scenario_schema.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/run_summary.hpp"

namespace quadtune {
namespace {

std::set<std::string> keys_of(const nlohmann::json& j) {
  std::set<std::string> out;
  for (const auto& [k, v] : j.items()) out.insert(k);
  return out;
}

TEST(ScenarioViolation, NamesTheTableTheKeyIsWrittenIn) {
  Scenario s;
  s.step = 0.0;
  auto v = scenario_violation(s);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->section, "simulation");
  EXPECT_EQ(v->violation.key, "step");
  EXPECT_EQ(v->violation.message, "simulation.step = 0: must be in (0, 0.1]");
  EXPECT_EQ(s.validate(), v->violation.message);

  s = Scenario{};
  s.plant = PlantCase::Perturbed;
  s.noise.variance = -1.0;
  v = scenario_violation(s);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->section, "scenarios");
  EXPECT_EQ(v->violation.named("scenarios[2].noise_variance"),
            "scenarios[2].noise_variance = -1: must be finite and >= 0");

  s = Scenario{};
  s.vehicle.m = -1.0;
  v = scenario_violation(s);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->section, "vehicle");
  EXPECT_EQ(v->violation.message, "vehicle.m = -1: must be finite and > 0");
}

TEST(ScenarioViolation, RulesAcrossKeysNameTheKeyAndItsValue) {
  Scenario s;
  s.wind_I = Vec3(1.0, 0.0, 0.0);  // no drag on the nominal plant
  auto v = scenario_violation(s);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->section, "scenarios");
  EXPECT_EQ(v->violation.key, "wind");
  EXPECT_EQ(v->violation.message.rfind("scenarios.wind = [1, 0, 0]: wind acts through the drag model", 0), 0u)
      << v->violation.message;

  s = Scenario{};
  s.rotor_time_constant = 1e-4;  // below the 1e-3 step
  v = scenario_violation(s);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->violation.named("--rotor-tau").rfind("--rotor-tau = 1e-04: must be 0 (instant rotors) or >= the step 0.001", 0), 0u)
      << v->violation.message;

  s = Scenario{};
  s.initial_attitude_offset = Vec3(0.0, 2.0, 0.0);
  v = scenario_violation(s);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->violation.message,
            "scenarios.initial_attitude_offset = [0, 2, 0]: roll and pitch must be in (-pi/2, pi/2)");

  s = Scenario{};
  s.plant = PlantCase::Perturbed;
  s.turbulence_w20 = 5.0;
  EXPECT_FALSE(scenario_violation(s));  // drag on, gusts allowed
}

TEST(ScenarioViolation, AKeyThatDoesNotApplyIsNotChecked) {
  // The nominal plant ignores the perturbation factor and has no noise.
  Scenario s;
  s.perturbation_factor = -1.0;
  s.noise.variance = -1.0;
  EXPECT_FALSE(scenario_violation(s));
  s.plant = PlantCase::Perturbed;
  ASSERT_TRUE(scenario_violation(s));
  EXPECT_EQ(scenario_violation(s)->violation.key, "perturbation_factor");
}

TEST(ScenarioJson, TheSchemasFieldsUnderTheRecordsNames) {
  const Scenario s;
  const nlohmann::json j = scenario_to_json(s);
  EXPECT_EQ(keys_of(j), (std::set<std::string>{"task", "traj", "scenario", "yaw", "feedforward", "actuator",
                                                "seed", "integrator", "step", "electrical", "objective"}));
  EXPECT_EQ(j["task"], "p2p");
  EXPECT_EQ(j["traj"], "T");
  EXPECT_EQ(j["scenario"], "nominal");
  EXPECT_EQ(j["integrator"], "bs3");
  EXPECT_EQ(j["step"], 1e-3);
  EXPECT_EQ(j["seed"], 1u);
  EXPECT_EQ(j["objective"], "L");
}

TEST(ScenarioJson, OverridesAndEffectsOnlyWhereSet) {
  Scenario s;
  s.plant = PlantCase::Perturbed;
  s.drag = false;
  s.noise.enabled = true;
  s.rotor_time_constant = 0.02;
  s.initial_position_offset = Vec3(0.5, 0.0, -1.0);
  s.seed = 7;
  nlohmann::json j = scenario_to_json(s);
  EXPECT_EQ(j["drag"], false);
  EXPECT_EQ(j["noise"], true);
  EXPECT_FALSE(j.contains("gyroscopic"));
  EXPECT_FALSE(j.contains("wind"));
  EXPECT_FALSE(j.contains("measurement_delay"));
  EXPECT_FALSE(j.contains("turbulence"));
  EXPECT_EQ(j["rotor_time_constant"], 0.02);
  EXPECT_EQ(j["initial_position_offset"], nlohmann::json::array({0.5, 0.0, -1.0}));

  s.drag = true;
  s.turbulence_w20 = 5.0;
  j = scenario_to_json(s);
  EXPECT_EQ(j["turbulence"], 5.0);
  EXPECT_EQ(j["turbulence_seed"], 7u);  // the noise seed, unless given
  s.turbulence_seed = 11;
  EXPECT_EQ(scenario_to_json(s)["turbulence_seed"], 11u);

  s.waypoints = PlanSpec{};
  EXPECT_EQ(scenario_to_json(s)["task"], "waypoints");
}

TEST(ScenarioJson, EveryFieldMarkedJsonIsWritten) {
  // A key added to a schema with in_json appears in the record without touching scenario_to_json.
  Scenario s;
  s.plant = PlantCase::Perturbed;
  s.drag = s.gyroscopic = s.noise.enabled = true;
  s.wind_I = Vec3(1.0, 0.0, 0.0);
  s.rotor_time_constant = 0.02;
  s.rotor_lag_state = RotorLagState::Speed;
  s.rotor_time_constant_down = 0.03;
  s.measurement_delay = 0.01;
  s.turbulence_w20 = 1.0;
  s.initial_position_offset = s.initial_attitude_offset = Vec3(0.1, 0.1, 0.1);
  const nlohmann::json j = scenario_to_json(s);
  for (const auto* sc : {&task_schema(), &scenario_entry_schema(), &simulation_schema()})
    for (const auto& f : sc->fields)
      if (f.json != schema::Json::Off)
        EXPECT_TRUE(j.contains(std::string(f.json_key.empty() ? f.key : f.json_key))) << f.key;
}

}  // namespace
}  // namespace quadtune
