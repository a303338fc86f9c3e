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
#include "core/atan.hpp"
#include "core/sin_cos.hpp"
#include "core/types.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

template <class T>
struct PositionErrors {
  Vec3Of<T> e_r;  ///< r_d - r [m]
  Vec3Of<T> e_v;  ///< r_d_dot - r_dot [m/s]
};

template <class T>
inline PositionErrors<T> position_errors(const MeasurementOf<T>& y, const Reference& ref) {
  return {ref.pos.cast<T>() - y.r_I, ref.vel.cast<T>() - y.v_I};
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
template <class T>
inline T apply_thrust_floor(T v, double v_min, const ControllerOptions& o,
                            ControllerOutputOf<T>& out) {
  if (!o.thrust_floor) return v;
  const MaskOf<T> below = v < T(v_min);
  out.thrust_floor_active = out.thrust_floor_active || below;
  return select(below, T(v_min), v);
}

/// The horizontal vector u turned into the yaw frame of psi, in the (roll, pitch) order of an
/// attitude command: (u_x s_psi - u_y c_psi, u_x c_psi + u_y s_psi). WC and MC command it
/// directly (the small-angle form of attitude_from_force).
template <class T, class Y>
inline Vec2Of<T> yaw_frame(T ux, T uy, const SinCosOf<Y>& psi) {
  return Vec2Of<T>(ux * psi.s - uy * psi.c, ux * psi.c + uy * psi.s);
}

/// (phi, theta) at yaw psi whose thrust axis R(phi, theta, psi) e_z is parallel to f
/// (f_z > 0): phi = atan(a / f_z), theta = atan(b / sqrt(a^2 + f_z^2)), (a, b) = yaw_frame(f).
template <class T, class Y>
inline Vec2Of<T> attitude_from_force(const Vec3Of<T>& f, const SinCosOf<Y>& psi) {
  const Vec2Of<T> h = yaw_frame(f.x(), f.y(), psi);
  return Vec2Of<T>(atan_of(h[0] / f.z()),
                   atan_of(h[1] / sqrt_of(h[0] * h[0] + f.z() * f.z())));
}

/// The end of every outer loop: the tilt limit on the raw command, the command filter's
/// acceleration and the position integrator's derivative.
template <class T>
inline void finish_outer_loop(const Vec2Of<T>& att_raw, const Vec3Of<T>& e_r,
                              const ControllerStateOf<T>& s, const ControllerOptions& o,
                              ControllerOutputOf<T>& out) {
  const TiltLimited<T> tilt = limit_tilt(att_raw, o);
  out.att_cmd = tilt.att_cmd;
  out.tilt_limit_active = tilt.active;
  out.att_d_ddot = command_filter_acceleration(out.att_cmd, s.att_d, s.att_d_dot, o.filter_wn);
  out.xi_dot = e_r;
}

}  // namespace quadtune
