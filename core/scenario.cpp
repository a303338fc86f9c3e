#include "core/scenario.hpp"

#include "core/format.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

namespace {
std::string bad(const char* field, double v, const char* want) {
  std::ostringstream os;
  os << "scenario." << field << " = " << format_number(v) << ": " << want;
  return os.str();
}
}  // namespace

std::optional<std::string> Scenario::validate() const {
  if (auto e = task.validate()) return e;
  if (waypoints) {
    if (auto e = waypoints->validate()) return "scenario.waypoints: " + *e;
    if (waypoints->waypoints.front().t != 0.0)
      return bad("waypoints[0].t", waypoints->waypoints.front().t, "the plan must start at t = 0");
  }
  if (auto e = vehicle.validate()) return e;
  if (auto e = controller.validate()) return e;
  if (auto e = cost.validate()) return e;
  if (!(perturbation_factor > 0.0) || !std::isfinite(perturbation_factor))
    return bad("perturbation_factor", perturbation_factor, "must be a finite number > 0");
  if (!(noise.variance >= 0.0) || !std::isfinite(noise.variance))
    return bad("noise.variance", noise.variance, "must be a finite number >= 0");
  if (!(noise.sensor_period > 0.0) || !std::isfinite(noise.sensor_period))
    return bad("noise.sensor_period", noise.sensor_period, "must be a finite number > 0 [s]");
  if (!(step > 0.0) || !(step <= 0.1))
    return bad("step", step, "must lie in (0, 0.1] s");
  if (method == IntegratorMethod::DP45 && (!(dp45_rtol > 0.0) || !(dp45_atol > 0.0)))
    return bad("dp45_rtol", dp45_rtol, "DP45 tolerances must be > 0");
  if (!wind_I.allFinite()) return "scenario.wind: must be finite";
  // Wind acts only through the drag model: wind on a plant without drag would be dropped.
  if (!wind_I.isZero(0.0) && !terms().drag)
    return "scenario.wind: wind acts through the drag model, which is off in this scenario; "
           "set drag = true or plant = \"perturbed\"";
  if (!(rotor_time_constant >= 0.0) || !std::isfinite(rotor_time_constant))
    return bad("rotor_time_constant", rotor_time_constant, "must be a finite number >= 0 [s]");
  if (rotor_time_constant > 0.0 && !(rotor_time_constant >= step))
    return bad("rotor_time_constant", rotor_time_constant,
               "must be 0 (instant rotors) or >= the step: a faster lag is a stiff state the "
               "fixed-step integrators cannot follow");
  if (!(measurement_delay >= 0.0) || !(measurement_delay <= kMaxMeasurementDelay))
    return bad("measurement_delay", measurement_delay, "must lie in [0, 0.1] s");
  if (!(turbulence_w20 >= 0.0) || !std::isfinite(turbulence_w20))
    return bad("turbulence", turbulence_w20, "W20 must be a finite number >= 0 [m/s]");
  // Like the constant wind, the gusts act only through the drag model.
  if (turbulence_w20 > 0.0 && !terms().drag)
    return "scenario.turbulence: the gusts act through the drag model, which is off in this "
           "scenario; set drag = true or plant = \"perturbed\"";
  if (!initial_position_offset.allFinite())
    return "scenario.initial_position_offset: must be finite";
  if (!initial_attitude_offset.allFinite())
    return "scenario.initial_attitude_offset: must be finite";
  for (int i = 0; i < 2; ++i)
    if (!(std::abs(initial_attitude_offset[i]) < 1.5707963267948966))
      return bad(i == 0 ? "initial_attitude_offset[0]" : "initial_attitude_offset[1]",
                 initial_attitude_offset[i], "roll and pitch must lie in (-pi/2, pi/2) rad");
  return divergence.validate();
}

DisturbanceTerms Scenario::terms() const {
  const bool p = perturbed();
  DisturbanceTerms t;
  t.drag = drag.value_or(p);
  t.gyroscopic = gyroscopic.value_or(p);
  // A zero variance is no noise: the run then takes the noise-free path exactly.
  t.noise = noise.enabled.value_or(p) && noise.variance > 0.0;
  t.rotor_lag = rotor_time_constant > 0.0;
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
std::optional<PlantCase> parse_plant_case(std::string_view s) {
  if (s == "nominal") return PlantCase::Nominal;
  if (s == "perturbed") return PlantCase::Perturbed;
  return std::nullopt;
}
std::string_view feedforward_name(FeedForward f) { return f == FeedForward::Full ? "full" : "none"; }
std::optional<FeedForward> parse_feedforward(std::string_view s) {
  if (s == "full") return FeedForward::Full;
  if (s == "none") return FeedForward::None;
  return std::nullopt;
}
std::string_view profile_name(Profile p) { return p == Profile::Default ? "default" : "paper"; }
std::optional<Profile> parse_profile(std::string_view s) {
  if (s == "default") return Profile::Default;
  if (s == "paper") return Profile::Paper;
  return std::nullopt;
}
std::string_view actuator_name(ActuatorMode m) {
  return m == ActuatorMode::Ideal ? "ideal" : "clipped";
}
std::optional<ActuatorMode> parse_actuator(std::string_view s) {
  if (s == "ideal") return ActuatorMode::Ideal;
  if (s == "clipped") return ActuatorMode::Clipped;
  return std::nullopt;
}

}  // namespace quadtune
