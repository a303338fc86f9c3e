#pragma once
// One closed-loop run of PX4's cascade flying an airframe (docs/px4.md#one-run): the loops at
// their rates and in PX4's order within an instant, in float32; the airframe plant in double,
// integrated by RK4 with the motor commands held over each step; the metrics as extra RK4
// states. Deterministic: its one random input, the optional Dryden gust, is a function of its seed.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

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
  /// Dryden gusts added to the wind (docs/px4.md#rotor-drag-wind-and-delay): W20 [m/s], 0 = none.
  double turbulence_w20 = 0.0;
  std::uint64_t turbulence_seed = 1;  ///< the gusts' streams
  double delay = 0.0;               ///< measurement delay [s], a whole number of plant steps
  bool rotor_drag = true;           ///< rotor drag and rolling moment
  bool quantize_esc = false;        ///< round the speed command to an integer, as gz's bridge does
  /// Start at the task's first setpoint (position and yaw) instead of its start state: the
  /// vehicle then begins in trim exactly, which is how a trim hold is checked.
  bool start_at_setpoint = false;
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
  /// Largest tilt over the plant-step ends (the flown ones, the diverging one included): the
  /// angle acos(R(q)_22) between the body z axis and the vertical [rad].
  double peak_tilt = 0.0;
  /// Largest motor current over the plant-step ends and the four motors, k_m k_T Omega_i^2 / K_t [A].
  double peak_current = 0.0;
  // What the run used.
  double hover_thrust = 0.0, hover_thrust_trim = 0.0, hover_rotor_speed = 0.0;
  // The state at the end.
  Eigen::Vector3d final_position, final_velocity, final_omega;
  Eigen::Vector4d final_q, final_rotor_speed;
};

/// `sink`, when given, receives every `sink_every`-th instant (20: every 10 ms at h = 500 us).
/// Throws SettingsError for a delay or duration that is not a whole number of steps, a wind or
/// turbulence with rotor drag off, or a turbulence the Dryden model refuses.
[[nodiscard]] Px4Metrics simulate_px4(const Airframe& airframe, const CascadeSettings& settings,
                                      const RunOptions& options,
                                      const std::function<void(const Px4Sample&)>& sink = {},
                                      int sink_every = 20);

/// One run of a lane batch (simulate_px4_lanes): its airframe and PX4 settings, its wind and
/// its measurement delay and its gusts; the rest of its RunOptions is the batch's.
struct Px4LaneRun {
  const Airframe* airframe = nullptr;
  const CascadeSettings* settings = nullptr;
  Eigen::Vector3d wind_ned = Eigen::Vector3d::Zero();  ///< [m/s]
  double delay = 0.0;                                   ///< [s]
  double turbulence_w20 = 0.0;                          ///< [m/s]
  std::uint64_t turbulence_seed = 1;
};

/// Runs per call of simulate_px4_lanes: one AVX-512 register of doubles.
inline constexpr int kPx4LaneWidth = 8;

/// Up to kPx4LaneWidth runs in lockstep in the SIMD lanes of this thread
/// (docs/model.md#simulations-in-lanes), through the kernel set_lane_target() chose (Auto: the
/// best the machine has): result i equals simulate_px4(*runs[i].airframe, *runs[i].settings, o)
/// bit for bit, where o is `shared` with runs[i]'s wind, delay and turbulence (shared's are not
/// read). A run that diverges stops counting there, as its scalar run
/// does; the others go on. The batch shares what decides the loops' schedule: the task,
/// duration, step, switches and the settings' loop periods (gyro period, rate and attitude
/// dividers, position period). Throws SettingsError for 0 or more than kPx4LaneWidth runs, a
/// run missing its airframe or settings, a run simulate_px4 would refuse, or settings whose
/// loop periods differ from the first run's, naming the run (runs[i]).
[[nodiscard]] std::vector<Px4Metrics> simulate_px4_lanes(std::span<const Px4LaneRun> runs, const RunOptions& shared);

/// The true vehicle's trim: rotor speed, actuator value and hover thrust (docs/px4.md#hover-thrust).
struct Trim {
  double rotor_speed = 0.0, command = 0.0, actuator = 0.0, hover_thrust = 0.0;
};
[[nodiscard]] Trim trim_of(const Airframe& airframe, const CascadeSettings& settings);

}  // namespace quadtune::px4
