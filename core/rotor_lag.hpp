#pragma once
// First-order rotor lag (docs/model.md#rotor-lag): the rotors' squared speeds follow the
// commanded ones,
//   d(w_k^2)/dt = (w_cmd,k^2 - w_k^2) / tau_m,
// and the plant receives the wrench of the lagged w^2 (mix, core/rotor_mixer.hpp). The state
// is w^2 rather than w because thrust and torques are linear in it: the lag is then the same
// first-order lag on the wrench, so the ideal actuator mode keeps its meaning (the command
// itself, only late) and tau_m -> 0 is the instant rotor exactly. About an operating point the
// two forms agree to first order (d(w^2) = 2 w dw), with the same tau_m.
//
// The second form lags the rotor speeds themselves, with separate time constants for speeding
// up and slowing down (an ESC and motor accelerate under drive and coast down under drag, so
// the two differ: Gazebo's motor model, which PX4's simulation flies, uses 12.5 and 25 ms):
//   dw_k/dt = (w_cmd,k - w_k) / tau,   tau = tau_up where w_cmd,k > w_k, else tau_down.
// The right-hand side is continuous (both branches are zero where w_cmd,k = w_k), so the
// fixed-step integrators follow it; tau_up = tau_down is a plain first-order lag on w.
//
// Inline: the simulation calls these at every solver stage.
#include "core/params.hpp"
#include "core/rotor_mixer.hpp"
#include "core/types.hpp"

namespace quadtune {

/// The w^2 the rotors are driven toward: in the ideal mode the unclipped inverse mix of the
/// command (which may be negative or above w_max^2, as the ideal mode applies any command), in
/// the clipped mode what the rotors can turn, `act.w_sq` of actuate().
template <class T>
inline Vec4Of<T> rotor_lag_target(const QuadParamsOf<T>& p, ActuatorMode mode,
                                  const WrenchOf<T>& command, const ActuatorOutputOf<T>& act) {
  return mode == ActuatorMode::Ideal ? inverse_mix(p, command) : act.w_sq;
}

/// d(w^2)/dt of the lag, with 1 / tau_m given.
template <class T>
inline Vec4Of<T> rotor_lag_rate(const Vec4Of<T>& target, const Vec4Of<T>& w_sq_lagged,
                                const T& inv_tau) {
  return (target - w_sq_lagged) * inv_tau;
}

/// Replaces what actuate() made of the command by what the lagged rotors do: w^2 clipped to
/// [0, w_max^2] and w for the power model and the gyroscopic torque, and the applied wrench
/// (of the lagged w^2 itself in the ideal mode, of the clipped one in the clipped mode).
/// `out_of_range` keeps judging the command.
template <class T>
inline void apply_rotor_lag(const QuadParamsOf<T>& p, ActuatorMode mode,
                            const Vec4Of<T>& w_sq_lagged, ActuatorOutputOf<T>& act) {
  const T w_sq_max = p.w_max * p.w_max;
  const T zero(0.0);
  for (int k = 0; k < 4; ++k) {
    const T v = w_sq_lagged[k];
    act.w_sq[k] = select(v >= zero, select(v <= w_sq_max, v, w_sq_max), zero);
    act.w[k] = sqrt_of(act.w_sq[k]);
  }
  act.applied = mix(p, mode == ActuatorMode::Ideal ? w_sq_lagged : act.w_sq);
}

/// Which quantity the rotor lag acts on (a setup's switch: the state is w^2 or w).
enum class RotorLagState {
  SquaredSpeed,  ///< d(w^2)/dt with one time constant (the wrench lags linearly)
  Speed,         ///< dw/dt with tau_up and tau_down
};

/// The speeds the lagged rotors are driven toward: the square root of the target w^2 (of
/// rotor_lag_target), 0 where that is negative (a rotor has no negative squared speed; in the
/// ideal mode the speed lag therefore cannot apply a negative rotor thrust, the squared-speed
/// lag can).
template <class T>
inline Vec4Of<T> rotor_speed_target(const Vec4Of<T>& w_sq_target) {
  const T zero(0.0);
  Vec4Of<T> r;
  for (int k = 0; k < 4; ++k) r[k] = sqrt_of(max_of(w_sq_target[k], zero));
  return r;
}

/// dw/dt of the speed lag, with 1 / tau_up and 1 / tau_down given.
template <class T>
inline Vec4Of<T> rotor_speed_lag_rate(const Vec4Of<T>& target, const Vec4Of<T>& w_lagged,
                                      const T& inv_tau_up, const T& inv_tau_down) {
  Vec4Of<T> r;
  for (int k = 0; k < 4; ++k) {
    const T e = target[k] - w_lagged[k];
    r[k] = e * select(target[k] > w_lagged[k], inv_tau_up, inv_tau_down);
  }
  return r;
}

/// apply_rotor_lag for the speed lag: w clipped to [0, w_max] in the clipped mode (to >= 0 in
/// the ideal mode, which applies what the rotors turn), w^2 from it, and the wrench of w^2.
template <class T>
inline void apply_rotor_speed_lag(const QuadParamsOf<T>& p, ActuatorMode mode,
                                  const Vec4Of<T>& w_lagged, ActuatorOutputOf<T>& act) {
  const T zero(0.0);
  for (int k = 0; k < 4; ++k) {
    const T w = max_of(w_lagged[k], zero);
    act.w[k] = mode == ActuatorMode::Ideal ? w : min_of(w, p.w_max);
    act.w_sq[k] = act.w[k] * act.w[k];
  }
  act.applied = mix(p, act.w_sq);
}

}  // namespace quadtune
