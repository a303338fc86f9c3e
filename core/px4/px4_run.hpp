#pragma once
// One closed-loop run of PX4's cascade flying an airframe (docs/px4.md#one-run): the loops at
// their rates and in PX4's order within an instant, in float32; the airframe plant in double,
// integrated by RK4 with the motor commands held over each step; the metrics as extra RK4
// states. Deterministic: the run has no random input.
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/tasks.hpp"

namespace quadtune::px4 {

enum class HoverThrust {
  automatic,  ///< MPC_USE_HTE decides: 1 the true trim (a converged estimator), 0 MPC_THR_HOVER
  trim,       ///< the true vehicle's trim
  param,      ///< MPC_THR_HOVER
};

struct RunOptions {
  Task task = Task::step;
  double duration = 0.0;            ///< [s]; 0: the task's default
  int step_us = 500;                ///< plant step h [us]
  Eigen::Vector3d wind_ned = Eigen::Vector3d::Zero();  ///< [m/s], acts through rotor drag only
  double delay = 0.0;               ///< measurement delay [s], a whole number of plant steps
  bool rotor_drag = true;           ///< rotor drag and rolling moment
  bool quantize_esc = false;        ///< round the speed command to an integer, as gz's bridge does
  HoverThrust hover = HoverThrust::automatic;
  double divergence_radius = 5.0;   ///< [m] position error that ends a run as diverged
};

/// One row of a run's time series, at an instant after its loops and before its plant step.
struct Px4Sample {
  double t = 0.0;
  Eigen::Vector3d position, velocity, omega;
  Eigen::Vector4d q;  ///< w, x, y, z
  Eigen::Vector3d reference;
  double error = 0.0;
  Eigen::Vector4d rotor_speed, speed_command, actuator;
  double thrust_sp = 0.0, thrust_alloc = 0.0;
  Eigen::Vector3d torque_sp, rate_sp;
  double attitude_error_deg = 0.0;
  bool saturated = false;
};

struct Px4Metrics {
  double pos_rms = 0.0, pos_max = 0.0, att_rms_deg = 0.0, J_track = 0.0;
  double P_wrench_rms = 0.0, P_wrench_mean = 0.0, P_shaft_mean = 0.0, P_copper_mean = 0.0, P_elec_mean = 0.0;
  double L = 0.0;
  double t_settle_5cm = 0.0;
  std::optional<double> step_overshoot;  ///< px4-step only
  double alloc_saturated_frac = 0.0;
  bool diverged = false;
  std::optional<double> t_div;
  double T_flown = 0.0;
  int pos_update_failed = 0;
  // What the run used.
  double hover_thrust = 0.0, hover_thrust_trim = 0.0, hover_rotor_speed = 0.0;
  // The state at the end.
  Eigen::Vector3d final_position, final_velocity, final_omega;
  Eigen::Vector4d final_q, final_rotor_speed;
};

/// `sink`, when given, receives every `sink_every`-th instant (20: every 10 ms at h = 500 us).
/// Throws SettingsError for a delay or duration that is not a whole number of steps, or a wind
/// with rotor drag off.
[[nodiscard]] Px4Metrics simulate_px4(const Airframe& airframe, const CascadeSettings& settings,
                                      const RunOptions& options,
                                      const std::function<void(const Px4Sample&)>& sink = {},
                                      int sink_every = 20);

/// The true vehicle's trim: rotor speed, actuator value and hover thrust (docs/px4.md#hover-thrust).
struct Trim {
  double rotor_speed = 0.0, command = 0.0, actuator = 0.0, hover_thrust = 0.0;
};
[[nodiscard]] Trim trim_of(const Airframe& airframe, const CascadeSettings& settings);

}  // namespace quadtune::px4
