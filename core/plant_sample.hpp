#pragma once
// What one run's true world is: the vehicle's real parameters, the wind and its gusts, the
// measurement noise stream, the rotors' time constant, the sensors' delay and where the run
// starts. Everything here may differ from run to run within one batch (an uncertainty set
// draws one PlantSample per scenario); whether each effect acts at all is the setup's
// DisturbanceTerms (core/sim_setup.hpp): a magnitude whose term is off is not used.
#include <cstdint>
#include <optional>
#include <string>

#include "core/dryden_turbulence.hpp"
#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

/// The longest measurement delay a run accepts [s] (docs/model.md#measurement-delay).
inline constexpr double kMaxMeasurementDelay = 0.1;

struct PlantSample {
  QuadParams truth;                  ///< the true vehicle (the controllers keep the nominal one)
  Vec3 wind_I = Vec3::Zero();        ///< constant wind [m/s]; acts through drag
  std::uint64_t noise_seed = 1;      ///< measurement-noise stream
  double noise_variance = 1e-6;      ///< of x, y, z [m^2] and phi, theta, psi [rad^2]
  /// Rotor lag (term rotor_lag): the time constant of d(w^2)/dt = (w_cmd^2 - w^2) / tau, or of
  /// the speed lag while a rotor speeds up [s] (docs/model.md#rotor-lag).
  double rotor_time_constant = 0.0;
  /// The speed lag's time constant while a rotor slows down [s]; 0: rotor_time_constant (the
  /// squared-speed lag has one time constant and ignores this).
  double rotor_time_constant_down = 0.0;
  /// Delay of the measured position, velocity, attitude and rates [s], rounded to whole
  /// steps; at most kMaxMeasurementDelay (term delay).
  double measurement_delay = 0.0;
  /// Dryden turbulence: the mean wind speed at 20 ft, W20 [m/s] (term turbulence).
  double turbulence_w20 = 0.0;
  std::uint64_t turbulence_seed = 1;  ///< gust stream (its own generators, docs/robust.md)
  /// The run starts at the start state (the origin, level, psi = 0) plus these [m], [rad].
  Vec3 initial_position_offset = Vec3::Zero();
  Vec3 initial_attitude_offset = Vec3::Zero();  ///< (phi, theta, psi) [rad]

  [[nodiscard]] std::optional<std::string> validate() const;

  /// The time constant of a rotor slowing down under the speed lag.
  [[nodiscard]] double rotor_time_constant_slowing() const {
    return rotor_time_constant_down > 0.0 ? rotor_time_constant_down : rotor_time_constant;
  }

  /// The Dryden model this sample's gusts come from, sampled every dt
  /// (docs/model.md#dryden-turbulence): W20, the seed, the mean wind's heading, the airspeed
  /// |wind| (air convected past a hovering vehicle; the model's floor raises a calm to 1 m/s),
  /// the model's default altitude (10 m).
  [[nodiscard]] DrydenOptions turbulence_options(double dt) const;
};

}  // namespace quadtune
