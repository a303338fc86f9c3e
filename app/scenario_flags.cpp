#include "app/scenario_flags.hpp"

#include "app/command_registry.hpp"
#include "app/flag_errors.hpp"
#include "core/enums.hpp"
#include "core/scenario_schema.hpp"

namespace quadtune::app {

void ScenarioFlags::add_to(Command* cmd) {
  cmd->add_option("--task", task, task_kind_table().names() + " (docs/trajectories.md)")
      ->capture_default_str();
  cmd->add_option("--traj", traj, "NT (raw set points) | T (quintic trajectory design)")
      ->capture_default_str();
  cmd->add_option("--scenario", scenario,
                  "nominal | perturbed (1.2x mass and inertia, noise, drag, gyroscopic torque)")
      ->capture_default_str();
  cmd->add_option("--profile", profile,
                  "default (yaw shaped, feed-forward full) | paper (yaw steps; feed-forward "
                  "none on p2p, full on helix)")
      ->capture_default_str();
  cmd->add_option("--yaw", yaw, yaw_mode_table().names() + " (overrides the profile)");
  cmd->add_option("--feedforward", feedforward, feedforward_table().names() + " (overrides the profile)");
  cmd->add_option("--actuator", actuator, actuator_table().names() + " (docs/model.md)")
      ->capture_default_str();
  cmd->add_option("--integrator", integrator, integrator_table().names())->capture_default_str();
  cmd->add_option("--step", step, "integration step and recording grid [s]")->capture_default_str();
  cmd->add_option("--electrical", electrical,
                  electrical_term_table().names() + " (cost's electrical term)")
      ->capture_default_str();
  cmd->add_option("--noise", noise,
                  "on | off: measurement noise (default: on for --scenario perturbed, off for nominal)");
  cmd->add_option("--drag", drag,
                  "on | off: aerodynamic drag, through which wind acts (default: the scenario's)");
  cmd->add_option("--gyro", gyro, "on | off: rotor gyroscopic torque (default: the scenario's)");
  cmd->add_option("--wind", wind, "constant wind vx vy vz [m/s] (needs drag: --drag on or perturbed)")
      ->expected(3);
  cmd->add_option("--rotor-tau", rotor_tau,
                  "rotor time constant [s]: first-order lag of the rotors' squared speeds, "
                  "0 = instant (docs/model.md#rotor-lag)")
      ->capture_default_str();
  cmd->add_option("--delay", delay,
                  "measurement delay [s], rounded to whole steps, at most 0.1 "
                  "(docs/model.md#measurement-delay)")
      ->capture_default_str();
  cmd->add_option("--turbulence", turbulence,
                  "Dryden turbulence W20 [m/s], 0 = none; needs drag (docs/model.md#dryden-turbulence)")
      ->capture_default_str();
  turbulence_seed_flag =
      cmd->add_option("--turbulence-seed", turbulence_seed, "gust seed (default: --seed)");
  cmd->add_option("--initial-position-offset", initial_position_offset,
                  "dx dy dz [m]: the run starts there instead of the origin")
      ->expected(3);
  cmd->add_option("--initial-attitude-offset", initial_attitude_offset,
                  "dphi dtheta dpsi [rad]: the run starts at this attitude instead of level")
      ->expected(3);
  cmd->add_option("--seed", seed, "measurement-noise seed (perturbed scenario)")
      ->capture_default_str();
}

namespace {
[[noreturn]] void fail(const std::string& flag, const std::string& value, const std::string& want) {
  throw UsageError(flag + " = " + value + ": expected " + want);
}

/// A scenario's violation named by the flag that set the key (`--step = 0: must be in
/// (0, 0.1]`); a key no flag sets keeps its job-file key path.
std::string scenario_flag_message(const ScenarioViolation& e) {
  if (e.section == "simulation") return flag_message(e.violation, {{"step", "--step"}});
  if (e.section == "scenarios")
    return flag_message(e.violation, {{"wind", "--wind"},
                                      {"rotor_time_constant", "--rotor-tau"},
                                      {"measurement_delay", "--delay"},
                                      {"turbulence", "--turbulence"},
                                      {"seed", "--seed"},
                                      {"initial_position_offset", "--initial-position-offset"},
                                      {"initial_attitude_offset", "--initial-attitude-offset"}});
  return e.violation.message;
}
}  // namespace

Scenario ScenarioFlags::resolve() const {
  Scenario s;
  s.task.kind = parse_flag("--task", task, task_kind_table());
  s.task.traj = parse_flag("--traj", traj, traj_mode_table());
  s.plant = parse_flag("--scenario", scenario, plant_case_table());
  apply_profile(s, parse_flag("--profile", profile, profile_table()));
  if (!yaw.empty()) s.task.yaw = parse_flag("--yaw", yaw, yaw_mode_table());
  if (!feedforward.empty()) s.feedforward = parse_flag("--feedforward", feedforward, feedforward_table());
  s.actuator = parse_flag("--actuator", actuator, actuator_table());
  s.method = parse_flag("--integrator", integrator, integrator_table());
  s.cost.electrical = parse_flag("--electrical", electrical, electrical_term_table());
  auto on_off = [](const char* flag, const std::string& v) -> std::optional<bool> {
    if (v.empty()) return std::nullopt;
    if (v != "on" && v != "off") fail(flag, v, "on or off");
    return v == "on";
  };
  s.noise.enabled = on_off("--noise", noise);
  s.drag = on_off("--drag", drag);
  s.gyroscopic = on_off("--gyro", gyro);
  if (!wind.empty()) s.wind_I = Vec3(wind[0], wind[1], wind[2]);
  s.step = step;
  s.seed = seed;
  s.rotor_time_constant = rotor_tau;
  s.measurement_delay = delay;
  s.turbulence_w20 = turbulence;
  if (turbulence_seed_flag && turbulence_seed_flag->count() > 0) {
    if (!(turbulence > 0.0))
      fail("--turbulence-seed", std::to_string(turbulence_seed), "--turbulence W20 > 0 with it");
    s.turbulence_seed = turbulence_seed;
  }
  if (!initial_position_offset.empty())
    s.initial_position_offset =
        Vec3(initial_position_offset[0], initial_position_offset[1], initial_position_offset[2]);
  if (!initial_attitude_offset.empty())
    s.initial_attitude_offset =
        Vec3(initial_attitude_offset[0], initial_attitude_offset[1], initial_attitude_offset[2]);
  if (auto e = scenario_violation(s)) throw UsageError(scenario_flag_message(*e));
  return s;
}

}  // namespace quadtune::app
