#include "core/scenario_schema.hpp"

#include "core/enums.hpp"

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
                                     &task_kind_table, "the paper's task (docs/trajectories.md)"),
            enumeration<S, TrajMode>("traj", [](S& x) -> TrajMode& { return x.task.traj; },
                                     &traj_mode_table, "raw set points, or quintic trajectory design"),
            custom<S>("profile", "string", "`\"default\"`", quoted_names(profile_table()), "",
                      "sets yaw and feedforward: default = yaw shaped, feed-forward full; paper = "
                      "yaw steps, feed-forward none on p2p"),
            enumeration<S, YawMode>("yaw", [](S& x) -> YawMode& { return x.task.yaw; }, &yaw_mode_table,
                                    "overrides the profile"),
            enumeration<S, FeedForward>("feedforward", [](S& x) -> FeedForward& { return x.feedforward; },
                                        &feedforward_table, "overrides the profile"),
            boolean<S>("velocity_continuous_join",
                       [](S& x) -> bool& { return x.task.velocity_continuous_join; },
                       "helix-T: the quintic leaving the helix starts at the helix's velocity"),
            custom<S>("waypoints", "array of tables", "", "first `t` = 0", "",
                      "a general reference instead of the paper's task: `{ t = 0.0, pos = [x, y, z, "
                      "psi], vel = [...], acc = [...] }` (vel, acc optional, zero); the last `t` is "
                      "the task duration"),
        },
        {}};
    sc.fields[3].default_text = "from `profile`";
    sc.fields[4].default_text = "from `profile`";
    return sc;
  }();
  return s;
}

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
                                    "`\"nominal\"` = all off"),
          enumeration<S, ActuatorMode>("actuator", [](S& x) -> ActuatorMode& { return x.actuator; },
                                       &actuator_table, "docs/model.md"),
          number("perturbation_factor", &S::perturbation_factor, positive(), "",
                 "true mass and inertia / nominal; perturbed plant only (refused on a nominal one)"),
          optional_boolean<S>("drag", [](S& x) -> std::optional<bool>& { return x.drag; }, "from `plant`",
                              "aerodynamic drag force and torque (and so wind)"),
          optional_boolean<S>("gyroscopic", [](S& x) -> std::optional<bool>& { return x.gyroscopic; },
                              "from `plant`", "rotor gyroscopic torque"),
          optional_boolean<S>("noise", [](S& x) -> std::optional<bool>& { return x.noise.enabled; },
                              "from `plant`", "measurement noise on position and attitude"),
          number<S>("noise_variance", [](S& x) -> double& { return x.noise.variance; }, non_negative(),
                    "m^2, rad^2", "per channel; refused when noise is off"),
          number<S>("sensor_period", [](S& x) -> double& { return x.noise.sensor_period; }, positive(), "s",
                    "one sample per period, held in between; refused when noise is off"),
          custom<S>("wind", "[vx, vy, vz]", "`[0, 0, 0]`", "three finite numbers", "m/s",
                    "constant wind; acts through drag, so refused when drag is off"),
          custom<S>("rotor_time_constant", "number", "`0`", "0, or >= `[simulation] step`", "s",
                    "first-order lag of the rotors' squared speeds; 0 = instant rotors "
                    "(docs/model.md#rotor-lag)"),
          custom<S>("measurement_delay", "number", "`0`", "in [0, 0.1]", "s",
                    "the controller sees the grid sample this long ago, rounded to whole steps "
                    "(docs/model.md#measurement-delay)"),
          custom<S>("turbulence", "number", "`0`", "finite and >= 0", "m/s",
                    "Dryden turbulence intensity W20; the gusts add to `wind` in the drag model, so "
                    "refused when drag is off (docs/model.md#dryden-turbulence)"),
          custom<S>("turbulence_seed", "integer", "`seed`", "at least 0", "",
                    "the gusts' seed (a stream of its own); refused when `turbulence` is 0"),
          custom<S>("initial_position_offset", "[dx, dy, dz]", "`[0, 0, 0]`", "three finite numbers",
                    "m", "the run starts here instead of the origin (docs/model.md#initial-state-offsets)"),
          custom<S>("initial_attitude_offset", "[dphi, dtheta, dpsi]", "`[0, 0, 0]`",
                    "three finite numbers, roll and pitch in (-pi/2, pi/2)", "rad",
                    "the start attitude instead of level"),
          custom<S>("weight", "number", "`1`", "> 0", "", "weight in the mean"),
          custom<S>("seed", "integer", "`1`", "at least 0", "", "measurement-noise seed"),
          custom<S>("seeds", "array of integers", "", "at least 0 each, non-empty", "",
                    "`seeds = [1, 2, 3]` expands the entry to one scenario per seed"),
      },
      {}};
  return s;
}

const schema::Schema<Scenario>& simulation_schema() {
  using namespace schema;
  using S = Scenario;
  static const Schema<S> s{
      "simulation",
      {
          enumeration<S, IntegratorMethod>(
              "integrator", [](S& x) -> IntegratorMethod& { return x.method; }, &integrator_table,
              "the ODE solver (docs/model.md)"),
          number("step", &S::step, in_range({0.0, false}, {0.1, true}), "s",
                 "fixed step, and the recording grid"),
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
