#include "app/scenario_flags.hpp"

#include "app/command_registry.hpp"

namespace quadtune::app {

void ScenarioFlags::add_to(CLI::App* cmd) {
  cmd->add_option("--task", task, "p2p | helix (docs/trajectories.md)")->capture_default_str();
  cmd->add_option("--traj", traj, "NT (raw set points) | T (quintic trajectory design)")
      ->capture_default_str();
  cmd->add_option("--scenario", scenario,
                  "nominal | perturbed (1.2x mass and inertia, noise, drag, gyroscopic torque)")
      ->capture_default_str();
  cmd->add_option("--profile", profile,
                  "default (yaw shaped, feed-forward full) | paper (yaw steps; feed-forward "
                  "none on p2p, full on helix)")
      ->capture_default_str();
  cmd->add_option("--yaw", yaw, "shaped | steps (overrides the profile)");
  cmd->add_option("--feedforward", feedforward, "full | none (overrides the profile)");
  cmd->add_option("--actuator", actuator, "ideal | clipped (docs/model.md)")->capture_default_str();
  cmd->add_option("--integrator", integrator, "bs3 | rk4 | dp45")->capture_default_str();
  cmd->add_option("--step", step, "integration step and recording grid [s]")->capture_default_str();
  cmd->add_option("--electrical", electrical, "absolute | above_hover (cost's electrical term)")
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
}  // namespace

Scenario ScenarioFlags::resolve() const {
  Scenario s;
  const auto kind = parse_task_kind(task);
  if (!kind) fail("--task", task, "p2p or helix");
  s.task.kind = *kind;
  const auto tm = parse_traj_mode(traj);
  if (!tm) fail("--traj", traj, "NT or T");
  s.task.traj = *tm;
  const auto pc = parse_plant_case(scenario);
  if (!pc) fail("--scenario", scenario, "nominal or perturbed");
  s.plant = *pc;
  const auto pr = parse_profile(profile);
  if (!pr) fail("--profile", profile, "default or paper");
  apply_profile(s, *pr);
  if (!yaw.empty()) {
    const auto y = parse_yaw_mode(yaw);
    if (!y) fail("--yaw", yaw, "shaped or steps");
    s.task.yaw = *y;
  }
  if (!feedforward.empty()) {
    const auto f = parse_feedforward(feedforward);
    if (!f) fail("--feedforward", feedforward, "full or none");
    s.feedforward = *f;
  }
  const auto act = parse_actuator(actuator);
  if (!act) fail("--actuator", actuator, "ideal or clipped");
  s.actuator = *act;
  const auto m = parse_integrator(integrator);
  if (!m) fail("--integrator", integrator, "bs3, rk4 or dp45");
  s.method = *m;
  const auto el = parse_electrical_term(electrical);
  if (!el) fail("--electrical", electrical, "absolute or above_hover");
  s.cost.electrical = *el;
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
  if (auto e = s.validate()) throw UsageError(*e);
  return s;
}

}  // namespace quadtune::app
