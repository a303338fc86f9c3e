#pragma once
// The parts of the outer (position) loop that the four controllers share (docs/controllers.md):
// the errors it starts from, the thrust floor, the attitude whose thrust axis points along a
// force, and the tail that turns a raw attitude command into the command filter's input.
// Each controller keeps its own law in between. Inline, like core/command_filter.hpp: they
// run at every solver stage, and the products are kept in the order the controllers used to
// write them, so the results stay bit-identical.
#include <cmath>

#include "core/command_filter.hpp"
#include "core/controller.hpp"
#include "core/sin_cos.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

struct PositionErrors {
  Vec3 e_r;  ///< r_d - r [m]
  Vec3 e_v;  ///< r_d_dot - r_dot [m/s]
};

inline PositionErrors position_errors(const Measurement& y, const Reference& ref) {
  return {ref.pos - y.r_I, ref.vel - y.v_I};
}

/// f_min = thrust_floor_factor m^ g [N].
inline double thrust_floor_force(const ControllerContext& c) {
  return c.options.thrust_floor_factor * c.nominal.m * c.nominal.g;
}

/// The floor per unit mass, thrust_floor_factor g [m/s^2], for a law written in
/// accelerations (SC); not f_min / m^, which would round differently.
inline double thrust_floor_acceleration(const ControllerContext& c) {
  return c.options.thrust_floor_factor * c.nominal.g;
}

/// max(v, v_min) when the floor is on; sets out.thrust_floor_active when it acts.
inline double apply_thrust_floor(double v, double v_min, const ControllerOptions& o,
                                 ControllerOutput& out) {
  if (o.thrust_floor && v < v_min) {
    out.thrust_floor_active = true;
    return v_min;
  }
  return v;
}

/// The horizontal vector u turned into the yaw frame of psi, in the (roll, pitch) order of an
/// attitude command: (u_x s_psi - u_y c_psi, u_x c_psi + u_y s_psi). WC and MC command it
/// directly (the small-angle form of attitude_from_force).
inline Vec2 yaw_frame(double ux, double uy, const SinCos& psi) {
  return Vec2(ux * psi.s - uy * psi.c, ux * psi.c + uy * psi.s);
}

/// (phi, theta) at yaw psi whose thrust axis R(phi, theta, psi) e_z is parallel to f
/// (f_z > 0): phi = atan(a / f_z), theta = atan(b / sqrt(a^2 + f_z^2)), (a, b) = yaw_frame(f).
inline Vec2 attitude_from_force(const Vec3& f, const SinCos& psi) {
  const Vec2 h = yaw_frame(f.x(), f.y(), psi);
  return Vec2(std::atan(h[0] / f.z()), std::atan(h[1] / std::sqrt(h[0] * h[0] + f.z() * f.z())));
}

/// The end of every outer loop: the tilt limit on the raw command, the command filter's
/// acceleration and the position integrator's derivative.
inline void finish_outer_loop(const Vec2& att_raw, const Vec3& e_r, const ControllerState& s,
                              const ControllerOptions& o, ControllerOutput& out) {
  const TiltLimited tilt = limit_tilt(att_raw, o);
  out.att_cmd = tilt.att_cmd;
  out.tilt_limit_active = tilt.active;
  out.att_d_ddot = command_filter_acceleration(out.att_cmd, s.att_d, s.att_d_dot, o.filter_wn);
  out.xi_dot = e_r;
}

}  // namespace quadtune
