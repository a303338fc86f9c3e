#pragma once
// Everything the cascade reads from PX4's parameters, in the form its laws use (gains already
// multiplied by K, angles in radians, loop dividers): built once per gain set, so the loop
// takes numbers, never names (docs/px4.md#parameters).
#include <array>
#include <stdexcept>
#include <string>

#include "core/px4/attitude_control.hpp"
#include "core/px4/control_allocation.hpp"
#include "core/px4/parameters.hpp"
#include "core/px4/position_control.hpp"
#include "core/px4/rate_control.hpp"

namespace quadtune::px4 {

/// Refused settings: a message naming the parameter, its value and the rule.
struct SettingsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CascadeSettings {
  // Loop schedule, in microseconds and gyro samples.
  int gyro_period_us = 2500;      ///< raw gyro sample period (1e6 / f_g)
  int rate_divider = 1;           ///< N_r: rate loop on every N_r-th gyro sample
  int attitude_divider = 2;       ///< N_a
  int position_period_us = 10000; ///< EKF2_PREDICT_US
  float gyro_hz = 400.f;
  float gyro_cutoff_hz = 40.f;
  float dgyro_cutoff_hz = 30.f;

  RateGains rate;
  AttitudeGains attitude;
  PositionGains position;  ///< hover_thrust is set per run (docs/px4.md#hover-thrust)
  float thr_hover_param = 0.5f;  ///< MPC_THR_HOVER after its clamp
  bool use_hover_estimate = true; ///< MPC_USE_HTE

  std::array<RotorGeometry, 4> rotors{};
  int ca_method = 2;
  float thr_mdl_fac = 0.f;
  float esc_min = 0.f, esc_max = 1000.f;  ///< SIM_GZ_EC_MIN1 / MAX1, ordered (PX4 swaps a reversed pair)
  bool esc_from_params = false;           ///< SIM_GZ_EC_MIN1/MAX1 were set: the gz SITL output chain
};

/// Throws SettingsError for a refused feature (unsupported_setting) or a loop period that is not
/// a whole number of plant steps `h_us`.
[[nodiscard]] CascadeSettings cascade_settings(const ParamSet& params, int h_us = 500, float gyro_hz = 400.f);

/// The rotor speed command [rad/s] for actuator value u in [0, 1]: PX4's thrust curve inverted
/// (THR_MDL_FAC), then the output range. Generic over the float type F (float, or Lanes<W, float>).
template <class F>
[[nodiscard]] inline F motor_speed_command_of(F u, F thr_mdl_fac, F esc_min, F esc_max) {
  const F f = thr_mdl_fac;
  // Invert u = f x^2 + (1 - f) x: thrust grows with the square of the command on a real ESC.
  const F a = f;
  const F b = F(1.f) - f;
  const F curve = -b / (F(2.f) * a) + sqrt_of(b * b / (F(4.f) * a * a) + u / a);
  const F x = select(f > F(kFltEpsilon) && f <= F(1.f) && u > F(kFltEpsilon), curve, u);
  const F v = F(2.f) * x - F(1.f);
  const F A = (esc_max - esc_min) / F(2.f);
  const F B = esc_min + A;
  return A * v + B;
}
[[nodiscard]] float motor_speed_command(float u, float thr_mdl_fac, float esc_min, float esc_max);

}  // namespace quadtune::px4
