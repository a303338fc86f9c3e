#include "core/scenario_schema.hpp"

#include "core/enums.hpp"
#include "core/format.hpp"

#include <cmath>

namespace quadtune {

namespace {
/// `"a"`, `"b"` for a Custom field's allowed column (built once, kept for the schema's life).
template <class E>
std::string_view quoted_names(const EnumTable<E>& t) {
  static const std::string s = [&] {
    std::string out;
    for (const auto& e : t.entries()) out += (out.empty() ? "`\"" : ", `\"") + std::string(e.name) + "\"`";
    return out;
  }();
  return s;
}
}  // namespace

const schema::Schema<Scenario>& task_schema() {
  using namespace schema;
  using S = Scenario;
  static const Schema<S> s = [] {
    Schema<S> sc{
        "task",
        {
            enumeration<S, TaskKind>("kind", [](S& x) -> TaskKind& { return x.task.kind; },
                                     &task_kind_table, "the paper's task (docs/trajectories.md)")
                .in_json(Json::Always, "task"),
            enumeration<S, TrajMode>("traj", [](S& x) -> TrajMode& { return x.task.traj; },
                                     &traj_mode_table, "raw set points, or quintic trajectory design")
                .in_json(Json::Always),
            custom<S>("profile", "string", "`\"default\"`", quoted_names(profile_table()), "",
                      "sets yaw and feedforward: default = yaw shaped, feed-forward full; paper = "
                      "yaw steps, feed-forward none on p2p"),
            enumeration<S, YawMode>("yaw", [](S& x) -> YawMode& { return x.task.yaw; }, &yaw_mode_table,
                                    "overrides the profile")
                .docs("from `profile`")
                .in_json(Json::Always),
            enumeration<S, FeedForward>("feedforward", [](S& x) -> FeedForward& { return x.feedforward; },
                                        &feedforward_table, "overrides the profile")
                .docs("from `profile`")
                .in_json(Json::Always),
            boolean<S>("velocity_continuous_join",
                       [](S& x) -> bool& { return x.task.velocity_continuous_join; },
                       "helix-T: the quintic leaving the helix starts at the helix's velocity"),
            custom<S>("waypoints", "array of tables", "", "first `t` = 0", "",
                      "a general reference instead of the paper's task: `{ t = 0.0, pos = [x, y, z, "
                      "psi], vel = [...], acc = [...] }` (vel, acc optional, zero); the last `t` is "
                      "the task duration"),
        },
        {}};
    return sc;
  }();
  return s;
}

namespace {
bool drag_on(const Scenario& s) { return s.drag.value_or(s.perturbed()); }
bool noise_on(const Scenario& s) { return s.noise.enabled.value_or(s.perturbed()); }

/// The rules across keys of a scenario, for scenarios built in code (the command-line flags)
/// as much as for job files, whose reader refuses the keys that do not apply before.
std::optional<schema::Violation> scenario_rules(const Scenario& s, const schema::Schema<Scenario>& sc) {
  // Wind and gusts act only through the drag model: on a plant without drag they would be dropped.
  if (!s.wind_I.isZero(0.0) && !s.terms().drag)
    return sc.violation(s, "wind", "wind acts through the drag model, which is off in this scenario; "
                                   "set drag = true or plant = \"perturbed\"");
  if (s.turbulence_w20 > 0.0 && !s.terms().drag)
    return sc.violation(s, "turbulence", "the gusts act through the drag model, which is off in this "
                                         "scenario; set drag = true or plant = \"perturbed\"");
  if (s.rotor_time_constant > 0.0 && !(s.rotor_time_constant >= s.step))
    return sc.violation(s, "rotor_time_constant",
                        "must be 0 (instant rotors) or >= the step " + format_number(s.step) +
                            ": a faster lag is a stiff state the fixed-step integrators cannot follow");
  if (s.rotor_time_constant_down > 0.0 && s.rotor_lag_state != RotorLagState::Speed)
    return sc.violation(s, "rotor_time_constant_down",
                        "belongs to the speed lag; set rotor_lag = \"speed\" (the squared-speed "
                        "lag has one time constant)");
  if (s.rotor_time_constant_down > 0.0 && !(s.rotor_time_constant_down >= s.step))
    return sc.violation(s, "rotor_time_constant_down",
                        "must be 0 (the same as rotor_time_constant) or >= the step " +
                            format_number(s.step) +
                            ": a faster lag is a stiff state the fixed-step integrators cannot follow");
  for (int i = 0; i < 2; ++i)
    if (!(std::abs(s.initial_attitude_offset[i]) < kPi / 2.0))
      return sc.violation(s, "initial_attitude_offset", "roll and pitch must be in (-pi/2, pi/2)");
  return std::nullopt;
}
}  // namespace

const schema::Schema<Scenario>& scenario_entry_schema() {
  using namespace schema;
  using S = Scenario;
  static const Schema<S> s{
      "scenarios",
      {
          custom<S>("label", "string", "plant name", "", "", "for reports"),
          enumeration<S, PlantCase>("plant", [](S& x) -> PlantCase& { return x.plant; }, &plant_case_table,
                                    "a preset (docs/model.md): `\"perturbed\"` = true mass and inertia x "
                                    "`perturbation_factor`, drag, gyroscopic torque and noise on; "
                                    "`\"nominal\"` = all off")
              .in_json(Json::Always, "scenario"),
          enumeration<S, ActuatorMode>("actuator", [](S& x) -> ActuatorMode& { return x.actuator; },
                                       &actuator_table, "docs/model.md")
              .in_json(Json::Always),
          number("perturbation_factor", &S::perturbation_factor, positive(), "",
                 "true mass and inertia / nominal; perturbed plant only (refused on a nominal one)")
              .only_when(&S::perturbed,
                         "scales the true mass and inertia of the perturbed plant only; this "
                         "scenario's plant is \"nominal\" (set plant = \"perturbed\")"),
          optional_boolean<S>("drag", [](S& x) -> std::optional<bool>& { return x.drag; }, "from `plant`",
                              "aerodynamic drag force and torque (and so wind)")
              .in_json(Json::WhenSet),
          optional_boolean<S>("gyroscopic", [](S& x) -> std::optional<bool>& { return x.gyroscopic; },
                              "from `plant`", "rotor gyroscopic torque")
              .in_json(Json::WhenSet),
          optional_boolean<S>("noise", [](S& x) -> std::optional<bool>& { return x.noise.enabled; },
                              "from `plant`", "measurement noise on position and attitude")
              .in_json(Json::WhenSet),
          number<S>("noise_variance", [](S& x) -> double& { return x.noise.variance; }, non_negative(),
                    "m^2, rad^2", "per channel; refused when noise is off")
              .only_when(noise_on, "sets the measurement noise, which is off in this scenario (set "
                                   "noise = true)"),
          number<S>("sensor_period", [](S& x) -> double& { return x.noise.sensor_period; }, positive(), "s",
                    "one sample per period, held in between; refused when noise is off")
              .only_when(noise_on, "sets the measurement noise, which is off in this scenario (set "
                                   "noise = true)"),
          vector3("wind", &S::wind_I, finite_number(), "m/s",
                  "constant wind; acts through drag, so refused when drag is off")
              .docs("", "three finite numbers", "[vx, vy, vz]")
              .only_when(drag_on, "acts through the drag model, which is off in this scenario (set "
                                  "drag = true)")
              .in_json(Json::WhenSet),
          number("rotor_time_constant", &S::rotor_time_constant, non_negative(), "s",
                 "first-order lag of the rotors (of their speeds while speeding up with "
                 "`rotor_lag = \"speed\"`); 0 = instant rotors (docs/model.md#rotor-lag)")
              .docs("", "0, or >= `[simulation] step`")
              .in_json(Json::WhenSet),
          enumeration<S, RotorLagState>("rotor_lag", [](S& x) -> RotorLagState& { return x.rotor_lag_state; },
                                        &rotor_lag_state_table,
                                        "what the rotor lag acts on (docs/model.md#rotor-lag); refused "
                                        "without `rotor_time_constant`")
              .only_when([](const S& x) { return x.rotor_time_constant > 0.0; },
                         "chooses the rotor lag's form, which is off in this scenario (set "
                         "rotor_time_constant > 0)")
              .in_json(Json::WhenSet),
          number("rotor_time_constant_down", &S::rotor_time_constant_down, non_negative(), "s",
                 "the speed lag's time constant while a rotor slows down; 0 = "
                 "`rotor_time_constant` (docs/model.md#rotor-lag)")
              .docs("", "0, or >= `[simulation] step`")
              .only_when([](const S& x) { return x.rotor_lag_state == RotorLagState::Speed; },
                         "belongs to the speed lag (set rotor_lag = \"speed\")")
              .in_json(Json::WhenSet),
          number("measurement_delay", &S::measurement_delay,
                 in_range({0.0, true}, {kMaxMeasurementDelay, true}), "s",
                 "the controller sees the grid sample this long ago, rounded to whole steps "
                 "(docs/model.md#measurement-delay)")
              .in_json(Json::WhenSet),
          number("turbulence", &S::turbulence_w20, non_negative(), "m/s",
                 "Dryden turbulence intensity W20; the gusts add to `wind` in the drag model, so "
                 "refused when drag is off (docs/model.md#dryden-turbulence)")
              .only_when([](const S& x) { return drag_on(x) || !(x.turbulence_w20 > 0.0); },
                         "the gusts act through the drag model, which is off in this scenario (set "
                         "drag = true)")
              .in_json(Json::WhenSet),
          // Written to JSON by scenario_to_json: with the turbulence, and `seed` when unset.
          optional_integer("turbulence_seed", &S::turbulence_seed, at_least(0), "`seed`",
                           "the gusts' seed (a stream of its own); refused when `turbulence` is 0")
              .only_when([](const S& x) { return x.turbulence_w20 > 0.0; },
                         "seeds the turbulence, which is off in this scenario (set turbulence = W20 > 0)"),
          vector3("initial_position_offset", &S::initial_position_offset, finite_number(), "m",
                  "the run starts here instead of the origin (docs/model.md#initial-state-offsets)")
              .docs("", "three finite numbers", "[dx, dy, dz]")
              .in_json(Json::WhenSet),
          vector3("initial_attitude_offset", &S::initial_attitude_offset, finite_number(), "rad",
                  "the start attitude instead of level")
              .docs("", "three finite numbers, roll and pitch in (-pi/2, pi/2)", "[dphi, dtheta, dpsi]")
              .in_json(Json::WhenSet),
          custom<S>("weight", "number", "`1`", "finite and > 0", "", "weight in the mean"),
          integer("seed", &S::seed, at_least(0), "measurement-noise seed").in_json(Json::Always),
          custom<S>("seeds", "array of integers", "", "at least 0 each, non-empty", "",
                    "`seeds = [1, 2, 3]` expands the entry to one scenario per seed"),
      },
      scenario_rules};
  return s;
}

std::optional<ScenarioViolation> scenario_violation(const Scenario& s) {
  auto in = [](std::string section, std::optional<schema::Violation> v) -> std::optional<ScenarioViolation> {
    if (!v) return std::nullopt;
    return ScenarioViolation{std::move(section), std::move(*v)};
  };
  if (auto e = s.task.validate()) return ScenarioViolation{"task", {"", *e}};
  if (s.waypoints) {
    if (auto e = s.waypoints->validate()) return ScenarioViolation{"task", {"waypoints", "task.waypoints: " + *e}};
    const double t0 = s.waypoints->waypoints.front().t;
    if (t0 != 0.0) {
      schema::Violation v{"waypoints", "", "", "the first waypoint must be at t = 0"};
      v.message = "task.waypoints[0].t = " + format_number(t0) + ": " + v.what;
      return ScenarioViolation{"task", v};
    }
  }
  if (auto v = in("vehicle", quad_params_schema().first_violation(s.vehicle))) return v;
  if (auto v = in("controller.options", controller_options_schema().first_violation(s.controller))) return v;
  if (auto v = in("cost", cost_options_schema().first_violation(s.cost))) return v;
  if (auto v = in("simulation", simulation_schema().first_violation(s))) return v;
  return in("scenarios", scenario_entry_schema().first_violation(s));
}

const schema::Schema<Scenario>& simulation_schema() {
  using namespace schema;
  using S = Scenario;
  static const Schema<S> s{
      "simulation",
      {
          enumeration<S, IntegratorMethod>(
              "integrator", [](S& x) -> IntegratorMethod& { return x.method; }, &integrator_table,
              "the ODE solver (docs/model.md)")
              .in_json(Json::Always),
          number("step", &S::step, in_range({0.0, false}, {0.1, true}), "s",
                 "fixed step, and the recording grid")
              .in_json(Json::Always),
          number("dp45_rtol", &S::dp45_rtol, positive(), "", "DP45 relative tolerance"),
          number("dp45_atol", &S::dp45_atol, positive(), "", "DP45 absolute tolerance"),
          number<S>("max_tilt", [](S& x) -> double& { return x.divergence.max_tilt; },
                    in_range({0.0, false}, {kPi / 2.0, false, "pi/2"}), "rad",
                    "a roll or pitch beyond plus or minus this diverges"),
          number<S>("max_position_error", [](S& x) -> double& { return x.divergence.max_position_error; },
                    positive(), "m", "a position error (norm of r_d - r) above this diverges"),
          number<S>("divergence_penalty", [](S& x) -> double& { return x.divergence.penalty; },
                    positive(), "", "a diverged run costs penalty (2 - t_div / Ts)"),
      },
      {}};
  return s;
}

}  // namespace quadtune
