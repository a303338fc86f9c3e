#pragma once
// The attitude-command pipeline of SPEC §4 between a controller's outer and inner loops.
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
#include "core/controller.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

struct TiltLimited {
  Vec2 att_cmd = Vec2::Zero();  ///< (phi_cmd, theta_cmd) after the limit [rad]
  bool active = false;          ///< at least one angle was saturated
};

/// Saturates each angle at +-tilt_max when options.tilt_limit is on.
TiltLimited limit_tilt(const Vec2& att_raw, const ControllerOptions& options);

/// att_d_ddot = wn^2 (att_cmd - att_d) - 2 wn att_d_dot.
Vec2 command_filter_acceleration(const Vec2& att_cmd, const Vec2& att_d, const Vec2& att_d_dot,
                                 double wn);

struct DesiredAttitude {
  Vec3 eta = Vec3::Zero();       ///< eta_d [rad]
  Vec3 eta_dot = Vec3::Zero();   ///< [rad/s]
  Vec3 eta_ddot = Vec3::Zero();  ///< [rad/s^2]
};

/// eta_d and its derivatives from the filter state, the filter acceleration and the yaw
/// reference (step 3 above).
DesiredAttitude desired_attitude(const ControllerState& s, const Vec2& att_d_ddot,
                                 const Reference& ref);

}  // namespace quadtune
