#pragma once
// One value that fully describes a closed-loop run apart from the controller and its gains
// (SPEC §3, §6, §7): the task and its reference form, the vehicle and how the true plant
// differs from the controller's model, the sensors, the actuators, the solver and the cost.
// A run is a pure function of (Scenario, controller, gains).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/integrators/integrator.hpp"
#include "core/params.hpp"
#include "core/rotor_mixer.hpp"
#include "trajgen/plan.hpp"
#include "trajgen/task.hpp"

namespace quadtune {

enum class PlantCase {
  Nominal,    ///< plant = controller model, no disturbance
  Perturbed,  ///< the "-P" cases: heavier vehicle, noise, drag and gyroscopic torque
};

enum class FeedForward {
  Full,  ///< the controller receives the reference's velocity, acceleration and yaw rates
  None,  ///< position and yaw only; their derivatives are zero
};

/// The two readings of SPEC §3. Explicit yaw / feed-forward settings override a profile.
enum class Profile {
  Default,  ///< yaw shaped, feed-forward full
  Paper,    ///< yaw steps; feed-forward none on p2p, full on the helix
};

struct NoiseOptions {
  bool enabled = true;           ///< in the perturbed case only
  double variance = 1e-6;        ///< of x, y, z [m^2] and phi, theta, psi [rad^2]
  double sensor_period = 1e-3;   ///< one sample per period, held in between [s]
};

struct DivergenceOptions {
  double max_tilt = 1.2;              ///< |phi| or |theta| above this diverges [rad]
  double max_position_error = 10.0;   ///< ||r_d - r|| above this diverges [m]
  double penalty = 1e6;               ///< cost = penalty * (2 - t_div / Ts)
};

struct Scenario {
  TaskOptions task;                       ///< kind, NT/T, yaw shaping
  /// When set, the reference is this multi-segment plan (from a job file's waypoints) instead
  /// of the paper's task; it must start at t = 0, and its end time is Ts.
  std::optional<PlanSpec> waypoints;
  FeedForward feedforward = FeedForward::Full;
  PlantCase plant = PlantCase::Nominal;
  double perturbation_factor = 1.2;       ///< true m, Ixx, Iyy, Izz = factor x nominal
  ActuatorMode actuator = ActuatorMode::Ideal;
  std::uint64_t seed = 1;                 ///< measurement noise seed
  NoiseOptions noise;
  Vec3 wind_I = Vec3::Zero();             ///< constant wind in the perturbed case [m/s]

  QuadParams vehicle;                     ///< nominal vehicle (the controllers' model)
  ControllerOptions controller;

  IntegratorMethod method = IntegratorMethod::BS3;
  double step = 1e-3;                     ///< fixed step, and the recording grid [s]
  double dp45_rtol = 1e-8;                ///< DP45 only
  double dp45_atol = 1e-10;               ///< DP45 only

  CostOptions cost;
  DivergenceOptions divergence;

  [[nodiscard]] std::optional<std::string> validate() const;

  /// The true vehicle: nominal, or scaled in mass and inertia when perturbed.
  QuadParams true_vehicle() const;
  bool perturbed() const { return plant == PlantCase::Perturbed; }

  /// The reference generator this scenario describes.
  TaskReference reference() const;
};

/// Sets yaw and feed-forward from a profile for the scenario's task kind.
void apply_profile(Scenario& s, Profile p);

std::string_view plant_case_name(PlantCase c);
std::optional<PlantCase> parse_plant_case(std::string_view s);
std::string_view feedforward_name(FeedForward f);
std::optional<FeedForward> parse_feedforward(std::string_view s);
std::string_view profile_name(Profile p);
std::optional<Profile> parse_profile(std::string_view s);
std::string_view actuator_name(ActuatorMode m);
std::optional<ActuatorMode> parse_actuator(std::string_view s);

}  // namespace quadtune
