#pragma once
// What every run of a scenario shares, whatever the candidate gains or the sampled vehicle:
// the reference (built once and shared), how the controller sees it, the actuator, the
// solver, the cost, the divergence rule, and which disturbance terms act on the true plant.
//
// A closed-loop run is simulate(SimSetup, PlantSample, controller): the setup is uniform
// across a batch, the sample (core/plant_sample.hpp) and the gains vary per run. This split
// is the key by which a batch groups its runs (docs/architecture.md#setup-and-sample).
#include <memory>
#include <optional>
#include <string>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/integrators/integrator.hpp"
#include "core/params.hpp"
#include "core/plant_sample.hpp"
#include "core/rotor_lag.hpp"
#include "core/rotor_mixer.hpp"
#include "trajgen/task.hpp"

namespace quadtune {

enum class FeedForward {
  Full,  ///< the controller receives the reference's velocity, acceleration and yaw rates
  None,  ///< position and yaw only; their derivatives are zero
};

/// Which disturbance terms the true plant has. Each is a switch of the setup, so that every
/// run of a batch integrates the same equations; their magnitudes (wind, noise level, the
/// true parameters, the rotor time constant, the delay, the turbulence intensity) belong to
/// the sample. With every switch off a run is the paper's plant, bit for bit.
struct DisturbanceTerms {
  bool drag = false;        ///< aerodynamic drag force and torque, with the sample's wind
  bool gyroscopic = false;  ///< rotor gyroscopic torque
  bool noise = false;       ///< measurement noise on position and attitude
  /// First-order lag of the rotors, time constants from the sample; adds four states to the
  /// ODE (docs/model.md#rotor-lag).
  bool rotor_lag = false;
  /// What the lag acts on: the squared speeds (one time constant) or the speeds (up and down).
  RotorLagState rotor_lag_state = RotorLagState::SquaredSpeed;
  /// The controller sees the grid sample of the sample's delay ago, held over the step's
  /// stages (docs/model.md#measurement-delay).
  bool delay = false;
  /// Dryden gusts added to the wind the drag model sees; needs drag
  /// (docs/model.md#dryden-turbulence).
  bool turbulence = false;
};

struct DivergenceOptions {
  double max_tilt = 1.2;              ///< |phi| or |theta| above this diverges [rad]
  double max_position_error = 10.0;   ///< ||r_d - r|| above this diverges [m]
  double penalty = 1e6;               ///< cost = penalty * (2 - t_div / Ts)

  /// Messages name the [simulation] keys: "simulation.max_tilt = 2: must lie in (0, pi/2) rad".
  [[nodiscard]] std::optional<std::string> validate() const;
};

class StageReferences;

struct SimSetup {
  std::shared_ptr<const TaskReference> reference;  ///< never null in a valid setup
  /// Optional: `reference` sampled at every solver stage, shared by every run of this setup
  /// (core/stage_references.hpp; a tuning job's cases have one). Runs read the same values
  /// from it as they would compute.
  std::shared_ptr<const StageReferences> stage_references;
  FeedForward feedforward = FeedForward::Full;
  ActuatorMode actuator = ActuatorMode::Ideal;
  QuadParams nominal;                  ///< the controllers' model of the vehicle
  ControllerOptions controller;
  IntegratorMethod method = IntegratorMethod::BS3;
  double step = 1e-3;                  ///< fixed step, and the recording grid [s]
  double dp45_rtol = 1e-8;             ///< DP45 only
  double dp45_atol = 1e-10;            ///< DP45 only
  CostOptions cost;
  DivergenceOptions divergence;
  DisturbanceTerms terms;
  double sensor_period = 1e-3;         ///< noise: one sample per period, held in between [s]

  [[nodiscard]] std::optional<std::string> validate() const;

  /// Whether a sample can run under this setup: sample.validate() and what depends on both
  /// (a rotor time constant the step can integrate, a delay the step resolves, turbulence
  /// options). Empty when it can.
  [[nodiscard]] std::optional<std::string> validate_sample(const PlantSample& sample) const;

  /// The measurement delay of a sample in whole steps: round(measurement_delay / step).
  [[nodiscard]] long delay_steps(const PlantSample& sample) const;
};

/// The cost of a run that diverged at t_div (docs/model.md#divergence): penalty (2 - t/Ts),
/// so an earlier divergence costs more, and every diverged run more than any completed one.
[[nodiscard]] double divergence_penalty(const DivergenceOptions& o, double t_div, double Ts);

/// The one rule for a run that produced no usable cost (a NaN objective, an exception, gains
/// that cannot build a controller): it counts as the earliest divergence.
[[nodiscard]] inline double failure_penalty(const DivergenceOptions& o) {
  return divergence_penalty(o, 0.0, 1.0);
}

}  // namespace quadtune
