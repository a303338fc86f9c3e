#include "core/scenario.hpp"

#include "core/format.hpp"
#include "core/scenario_schema.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

// The rules live in the schemas of the tables a job file writes them in (core/scenario_schema.cpp),
// so a job, the flags and a scenario built in code are checked alike.
std::optional<std::string> Scenario::validate() const {
  if (auto v = scenario_violation(*this)) return v->violation.message;
  return std::nullopt;
}

DisturbanceTerms Scenario::terms() const {
  const bool p = perturbed();
  DisturbanceTerms t;
  t.drag = drag.value_or(p);
  t.gyroscopic = gyroscopic.value_or(p);
  // A zero variance is no noise: the run then takes the noise-free path exactly.
  t.noise = noise.enabled.value_or(p) && noise.variance > 0.0;
  t.rotor_lag = rotor_time_constant > 0.0;
  t.rotor_lag_state = rotor_lag_state;
  t.delay = measurement_delay > 0.0;
  t.turbulence = turbulence_w20 > 0.0;
  return t;
}

SimSetup Scenario::setup() const {
  if (auto e = validate()) throw std::invalid_argument(*e);
  SimSetup s;
  s.reference = std::make_shared<const TaskReference>(reference());
  s.feedforward = feedforward;
  s.actuator = actuator;
  s.nominal = vehicle;
  s.controller = controller;
  s.method = method;
  s.step = step;
  s.dp45_rtol = dp45_rtol;
  s.dp45_atol = dp45_atol;
  s.cost = cost;
  s.divergence = divergence;
  s.terms = terms();
  s.sensor_period = noise.sensor_period;
  return s;
}

PlantSample Scenario::sample() const {
  PlantSample p;
  p.truth = true_vehicle();
  p.wind_I = wind_I;
  p.noise_seed = seed;
  p.noise_variance = noise.variance;
  p.rotor_time_constant = rotor_time_constant;
  p.rotor_time_constant_down = rotor_time_constant_down;
  p.measurement_delay = measurement_delay;
  p.turbulence_w20 = turbulence_w20;
  p.turbulence_seed = turbulence_seed.value_or(seed);
  p.initial_position_offset = initial_position_offset;
  p.initial_attitude_offset = initial_attitude_offset;
  return p;
}

QuadParams Scenario::true_vehicle() const {
  return perturbed() ? vehicle.scaled_mass_inertia(perturbation_factor) : vehicle;
}

TaskReference Scenario::reference() const {
  return waypoints ? TaskReference(Plan(*waypoints)) : TaskReference(task);
}

void apply_profile(Scenario& s, Profile p) {
  if (p == Profile::Default) {
    s.task.yaw = YawMode::Shaped;
    s.feedforward = FeedForward::Full;
  } else {
    s.task.yaw = YawMode::Steps;
    s.feedforward = s.task.kind == TaskKind::Helix ? FeedForward::Full : FeedForward::None;
  }
}

std::string_view plant_case_name(PlantCase c) {
  return c == PlantCase::Nominal ? "nominal" : "perturbed";
}
std::string_view feedforward_name(FeedForward f) { return f == FeedForward::Full ? "full" : "none"; }
std::string_view profile_name(Profile p) { return p == Profile::Default ? "default" : "paper"; }
std::string_view actuator_name(ActuatorMode m) {
  return m == ActuatorMode::Ideal ? "ideal" : "clipped";
}

}  // namespace quadtune
