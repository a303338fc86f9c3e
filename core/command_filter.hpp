#pragma once
// The attitude-command pipeline of docs/controllers.md between a controller's outer and inner loops.
//
// 1. Tilt limit on the outer-loop command: |phi_cmd|, |theta_cmd| <= tilt_max.
// 2. Critically damped second-order filter per angle, natural frequency wn:
//      att_d_ddot = wn^2 (att_cmd - att_d) - 2 wn att_d_dot
//    Its states (att_d, att_d_dot) live in the simulation's ODE state; the simulation
//    starts them at the first command, so the outer loop must not read them.
// 3. The desired attitude the inner loop tracks:
//      eta_d        = (att_d,      psi_d)
//      eta_d_dot    = (att_d_dot,  psi_d_dot)
//      eta_d_ddot   = (att_d_ddot, psi_d_ddot)
//    roll and pitch from the filter, yaw and its rates from the reference.
//
// All three run at every solver stage of every controller, so they are inline here.
#include <algorithm>
#include <type_traits>

#include "core/controller.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

template <class T>
struct TiltLimited {
  Vec2Of<T> att_cmd = Vec2Of<T>::Zero();  ///< (phi_cmd, theta_cmd) after the limit [rad]
  MaskOf<T> active{};                     ///< at least one angle was saturated
};

/// Saturates each angle at +-tilt_max when options.tilt_limit is on.
template <class T>
inline TiltLimited<T> limit_tilt(const Vec2Of<T>& att_raw, const ControllerOptions& options) {
  TiltLimited<T> out;
  out.att_cmd = att_raw;
  if (!options.tilt_limit) return out;
  for (int i = 0; i < 2; ++i) {
    const T a = clamp_of(att_raw[i], T(-options.tilt_max), T(options.tilt_max));
    out.active = out.active || a != att_raw[i];
    out.att_cmd[i] = a;
  }
  return out;
}

/// att_d_ddot = wn^2 (att_cmd - att_d) - 2 wn att_d_dot.
template <class T>
inline Vec2Of<T> command_filter_acceleration(const Vec2Of<T>& att_cmd,
                                             const std::type_identity_t<Vec2Of<T>>& att_d,
                                             const std::type_identity_t<Vec2Of<T>>& att_d_dot,
                                             double wn) {
  return wn * wn * (att_cmd - att_d) - 2.0 * wn * att_d_dot;
}

template <class T>
struct DesiredAttitude {
  Vec3Of<T> eta = Vec3Of<T>::Zero();       ///< eta_d [rad]
  Vec3Of<T> eta_dot = Vec3Of<T>::Zero();   ///< [rad/s]
  Vec3Of<T> eta_ddot = Vec3Of<T>::Zero();  ///< [rad/s^2]
};

/// eta_d and its derivatives from the filter state, the filter acceleration and the yaw
/// reference (step 3 above).
template <class T>
inline DesiredAttitude<T> desired_attitude(const ControllerStateOf<T>& s,
                                           const Vec2Of<T>& att_d_ddot, const Reference& ref) {
  DesiredAttitude<T> d;
  d.eta << s.att_d[0], s.att_d[1], ref.psi;
  d.eta_dot << s.att_d_dot[0], s.att_d_dot[1], ref.psi_dot;
  d.eta_ddot << att_d_ddot[0], att_d_ddot[1], ref.psi_ddot;
  return d;
}

}  // namespace quadtune
