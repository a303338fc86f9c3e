#pragma once
// One value that fully describes a closed-loop run apart from the controller and its gains,
// as a user writes it (a [[scenarios]] entry, `simulate`'s flags): the task and its reference
// form, the vehicle and how the true plant differs from the controller's model, the sensors,
// the actuators, the solver and the cost (docs/model.md, docs/jobs.md).
//
// The simulation does not take a Scenario: setup() splits it into what a batch shares
// (SimSetup) and sample() into what one run draws (PlantSample); see docs/architecture.md.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/integrators/integrator.hpp"
#include "core/params.hpp"
#include "core/plant_sample.hpp"
#include "core/rotor_mixer.hpp"
#include "core/sim_setup.hpp"
#include "trajgen/plan.hpp"
#include "trajgen/task.hpp"

namespace quadtune {

/// A preset for the true plant; each term it switches can be overridden on its own.
enum class PlantCase {
  Nominal,    ///< plant = controller model, no disturbance
  Perturbed,  ///< the "-P" cases: heavier vehicle, noise, drag and gyroscopic torque
};

/// The two readings of the paper's task description (docs/model.md#profiles). Explicit yaw / feed-forward settings override a profile.
enum class Profile {
  Default,  ///< yaw shaped, feed-forward full
  Paper,    ///< yaw steps; feed-forward none on p2p, full on the helix
};

struct NoiseOptions {
  std::optional<bool> enabled;   ///< unset: as the plant preset says (on when perturbed)
  double variance = 1e-6;        ///< of x, y, z [m^2] and phi, theta, psi [rad^2]
  double sensor_period = 1e-3;   ///< one sample per period, held in between [s]
};

struct Scenario {
  TaskOptions task;                       ///< kind, NT/T, yaw shaping
  /// When set, the reference is this multi-segment plan (from a job file's waypoints) instead
  /// of the paper's task; it must start at t = 0, and its end time is Ts.
  std::optional<PlanSpec> waypoints;
  FeedForward feedforward = FeedForward::Full;
  PlantCase plant = PlantCase::Nominal;   ///< preset for the terms left unset below
  std::optional<bool> drag;               ///< aerodynamic drag (and wind); unset: the preset's
  std::optional<bool> gyroscopic;         ///< rotor gyroscopic torque; unset: the preset's
  double perturbation_factor = 1.2;       ///< perturbed: true m, Ixx, Iyy, Izz = factor x nominal
  ActuatorMode actuator = ActuatorMode::Ideal;
  std::uint64_t seed = 1;                 ///< measurement noise seed
  NoiseOptions noise;
  Vec3 wind_I = Vec3::Zero();             ///< constant wind [m/s]; needs drag on
  /// Effects the paper's plant does not have (docs/model.md); each is on when its magnitude
  /// is > 0, and off (today's plant, bit for bit) at the default 0.
  double rotor_time_constant = 0.0;       ///< first-order rotor lag tau_m [s]; >= step when on
  RotorLagState rotor_lag_state = RotorLagState::SquaredSpeed;  ///< what the lag acts on
  double rotor_time_constant_down = 0.0;  ///< speed lag while slowing [s]; 0: rotor_time_constant
  double measurement_delay = 0.0;         ///< delay of the measurements [s], in [0, 0.1]
  double turbulence_w20 = 0.0;            ///< Dryden turbulence W20 [m/s]; needs drag on
  std::optional<std::uint64_t> turbulence_seed;  ///< gust stream; unset: `seed`
  Vec3 initial_position_offset = Vec3::Zero();   ///< r0 = start (origin) + this [m]
  Vec3 initial_attitude_offset = Vec3::Zero();   ///< eta0 = this [rad]

  QuadParams vehicle;                     ///< nominal vehicle (the controllers' model)
  ControllerOptions controller;

  IntegratorMethod method = IntegratorMethod::BS3;
  double step = 1e-3;                     ///< fixed step, and the recording grid [s]
  double dp45_rtol = 1e-8;                ///< DP45 only
  double dp45_atol = 1e-10;               ///< DP45 only

  CostOptions cost;
  DivergenceOptions divergence;

  /// nullopt when valid; else the first violation, named by its job-file key path
  /// ("simulation.step = 0: must be in (0, 0.1]"; scenario_violation() says which table).
  [[nodiscard]] std::optional<std::string> validate() const;

  /// The true vehicle: nominal, or scaled in mass and inertia when perturbed.
  QuadParams true_vehicle() const;
  bool perturbed() const { return plant == PlantCase::Perturbed; }

  /// The disturbance terms in force: the preset's, with the overrides applied.
  DisturbanceTerms terms() const;

  /// The reference generator this scenario describes.
  TaskReference reference() const;

  /// What a batch shares (builds the reference once). Throws std::invalid_argument when the
  /// scenario is invalid.
  SimSetup setup() const;

  /// What this run draws: the true vehicle, the wind, the noise stream.
  PlantSample sample() const;
};

/// Sets yaw and feed-forward from a profile for the scenario's task kind.
void apply_profile(Scenario& s, Profile p);

std::string_view plant_case_name(PlantCase c);
std::string_view feedforward_name(FeedForward f);
std::string_view profile_name(Profile p);
std::string_view actuator_name(ActuatorMode m);

}  // namespace quadtune
