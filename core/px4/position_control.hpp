#pragma once
// PX4's position and velocity cascade (docs/px4.md#position-controller): position P to a
// velocity setpoint, velocity PID in acceleration units, acceleration to a thrust vector with a
// tilt limit, thrust priority for the vertical axis, and the anti-windups; then the attitude
// setpoint that points the thrust axis and keeps the yaw. Generic over the float type F
// (float, or Lanes<W, float>); each data-dependent case is a select() of both sides.
#include <cmath>
#include <limits>

#include "core/px4/float_math.hpp"
#include "core/px4/gyro_filter.hpp"

namespace quadtune::px4 {

template <class F>
struct PositionGainsOf {
  Vec3<F> pos_p;                 ///< MPC_XY_P, MPC_XY_P, MPC_Z_P
  Vec3<F> vel_p, vel_i, vel_d;   ///< MPC_{XY,Z}_VEL_{P,I,D}_ACC
  F vel_max_xy = 12.f, vel_max_up = 3.f, vel_max_down = 1.5f;
  F tilt_max = 0.7853982f;       ///< [rad]
  F thr_min = 0.12f, thr_max = 1.f, thr_xy_margin = 0.3f;
  F hover_thrust = 0.5f;
  Mask<F> decouple_acceleration = mask_all<F>(true);
  F vel_lp_alpha = 1.f;          ///< MPC_VEL_LP's filter at the loop rate (1: none)
  F veld_lp_alpha = 1.f;         ///< MPC_VELD_LP's filter
};
using PositionGains = PositionGainsOf<float>;

/// PX4's trajectory setpoint in float32; NaN entries are absent.
template <class F>
struct SetpointOf {
  Vec3<F> position, velocity, acceleration;
  F yaw = 0.f, yaw_rate = 0.f;
};
using SetpointF = SetpointOf<float>;

template <class F>
struct AttitudeSetpointOf {
  Quat<F> q_d;
  F yaw_rate = 0.f;
  F thrust = 0.f;  ///< collective |T_sp|, the body thrust setpoint is (0, 0, -thrust)
};
using AttitudeSetpoint = AttitudeSetpointOf<float>;

namespace detail {
/// v_sp = ff + p per axis, where an absent (NaN) term does not count.
template <class F>
inline Vec3<F> add_if_finite(Vec3<F> setpoint, Vec3<F> addition) {
  Vec3<F> r = setpoint;
  for (int a = 0; a < 3; ++a)
    r[a] = select(finite_of(addition[a]),
                  select(finite_of(setpoint[a]), setpoint[a] + addition[a], addition[a]), setpoint[a]);
  return r;
}
template <class F>
inline Vec3<F> zero_if_nan(Vec3<F> v) {
  for (int a = 0; a < 3; ++a) v[a] = select(is_nan_of(v[a]), F(0.f), v[a]);
  return v;
}
template <class F>
struct V2 {
  F x = 0.f, y = 0.f;
};
template <class F>
inline F norm2(V2<F> v) { return sqrt_of(v.x * v.x + v.y * v.y); }
template <class F>
inline V2<F> select_v2(Mask<F> m, V2<F> a, V2<F> b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y)};
}
}  // namespace detail

/// Limit a + b to a norm m, giving a (the position term) priority over b (the feed-forward).
/// PX4 returns from the first case that applies; here every case is computed and the first
/// that applies selected, so the checks are applied from the last to the first.
template <class F>
inline detail::V2<F> constrain_xy(detail::V2<F> a, detail::V2<F> b, F m) {
  using detail::norm2;
  using V2 = detail::V2<F>;
  const V2 s{a.x + b.x, a.y + b.y};
  const F na = norm2(a);
  const V2 a_to_m{a.x * (F(1.f) / na) * m, a.y * (F(1.f) / na) * m};
  const V2 d{b.x - a.x, b.y - a.y};
  const F nb = norm2(b);
  const V2 b_to_m{b.x * (F(1.f) / nb) * m, b.y * (F(1.f) / nb) * m};
  const V2 u{b.x * (F(1.f) / nb), b.y * (F(1.f) / nb)};
  const F mu = u.x * a.x + u.y * a.y;
  const F c = (a.x * a.x + a.y * a.y) - m * m;
  const F s2 = -mu + sqrt_of(mu * mu - c);
  V2 r{a.x + u.x * s2, a.y + u.y * s2};
  r = detail::select_v2(na < F(0.001f), b_to_m, r);
  r = detail::select_v2(norm2(d) < F(0.001f), a_to_m, r);
  r = detail::select_v2(na >= m, a_to_m, r);
  return detail::select_v2(norm2(s) <= m, s, r);
}

/// Tilt the unit vector `body` towards +z (NED up is -z: the world unit is e_z) so that its
/// angle from e_z is at most max_angle. Float32 quantises the angle (docs/px4.md#float32).
template <class F>
inline Vec3<F> limit_tilt(Vec3<F> body, F max_angle) {
  const Vec3<F> k{F(0.f), F(0.f), F(1.f)};
  const F d = dot(body, k);
  F angle = acos_of(d);
  angle = fmin_of(angle, max_angle);
  Vec3<F> rejection = body - d * k;
  rejection.x = select(norm_squared(rejection) < F(kFltEpsilon), F(1.f), rejection.x);
  return cos_of(angle) * k + sin_of(angle) * normalized(rejection);
}

/// The attitude whose body z axis is -thrust and whose heading is yaw.
template <class F>
inline AttitudeSetpointOf<F> thrust_to_attitude(Vec3<F> thrust, F yaw) {
  Vec3<F> body_z = -thrust;
  body_z.z = select(norm_squared(body_z) < F(kFltEpsilon), F(1.f), body_z.z);
  body_z = normalized(body_z);
  const Vec3<F> y_c{-sin_of(yaw), cos_of(yaw), F(0.f)};
  Vec3<F> body_x = cross(y_c, body_z);
  body_x = select(body_z.z < F(0.f), -body_x, body_x);
  body_x = select(abs_of(body_z.z) < F(0.000001f), Vec3<F>{F(0.f), F(0.f), F(1.f)}, body_x);
  body_x = normalized(body_x);
  const Vec3<F> body_y = cross(body_z, body_x);
  Mat3<F> R;
  for (int i = 0; i < 3; ++i) {
    R[i][0] = body_x[i];
    R[i][1] = body_y[i];
    R[i][2] = body_z[i];
  }
  AttitudeSetpointOf<F> sp;
  sp.q_d = quaternion_of(R);
  sp.thrust = norm(thrust);
  return sp;
}

template <class F>
class PositionControllerOf {
 public:
  PositionControllerOf() = default;
  explicit PositionControllerOf(const PositionGainsOf<F>& g) : g_(g) {
    for (int a = 0; a < 3; ++a) {
      vel_lpf_[a] = AlphaFilterOf<F>(g.vel_lp_alpha);
      veld_lpf_[a] = AlphaFilterOf<F>(g.veld_lp_alpha);
    }
  }

  /// One position tick with the measured position and velocity (NED); false (per lane) when
  /// PX4 would report the update as failed (a non-finite acceleration or thrust).
  Mask<F> update(Vec3<F> position, Vec3<F> velocity, const SetpointOf<F>& sp, F dt, AttitudeSetpointOf<F>& out) {
    // State filtering: the velocity low-pass and the derivative of the filtered velocity.
    Vec3<F> vel;
    Vec3<F> vel_dot;
    for (int a = 0; a < 3; ++a) {
      const F prev = vel_lpf_[a].state();
      vel[a] = vel_lpf_[a].update(velocity[a]);
      vel_dot[a] = veld_lpf_[a].update((vel[a] - prev) / dt);
    }
    // Position P.
    const Vec3<F> vel_sp_pos = emult(sp.position - position, g_.pos_p);
    Vec3<F> vel_sp = detail::add_if_finite(sp.velocity, vel_sp_pos);
    const Vec3<F> vp = detail::zero_if_nan(vel_sp_pos);
    const detail::V2<F> xy =
        constrain_xy(detail::V2<F>{vp.x, vp.y}, detail::V2<F>{vel_sp.x - vp.x, vel_sp.y - vp.y}, g_.vel_max_xy);
    vel_sp.x = xy.x;
    vel_sp.y = xy.y;
    vel_sp.z = clampf(vel_sp.z, -g_.vel_max_up, g_.vel_max_down);

    // Velocity PID.
    integral_.z = clampf(integral_.z, -kOneG, kOneG);
    Vec3<F> vel_error = vel_sp - vel;
    const Vec3<F> acc_pid = emult(vel_error, g_.vel_p) + integral_ - emult(vel_dot, g_.vel_d);
    const Vec3<F> acc_sp = detail::add_if_finite(sp.acceleration, acc_pid);
    Vec3<F> thr_sp = acceleration_to_thrust(acc_sp);

    const F thr_min = fmax_of(g_.thr_min, F(1e-3f));
    const Mask<F> stop_z = (thr_sp.z >= -thr_min && vel_error.z >= F(0.f)) ||
                           (thr_sp.z <= -g_.thr_max && vel_error.z <= F(0.f));
    vel_error.z = select(stop_z, F(0.f), vel_error.z);
    // Thrust priority: vertical first, with a horizontal margin.
    const F xy_norm = sqrt_of(thr_sp.x * thr_sp.x + thr_sp.y * thr_sp.y);
    const F thr_max_sq = g_.thr_max * g_.thr_max;
    const F allocated_xy = fmin_of(xy_norm, g_.thr_xy_margin);
    const F z_max_sq = thr_max_sq - allocated_xy * allocated_xy;
    thr_sp.z = fmax_of(thr_sp.z, -sqrt_of(z_max_sq));
    const F xy_max_sq = thr_max_sq - thr_sp.z * thr_sp.z;
    const F xy_max = select(xy_max_sq > F(0.f), sqrt_of(xy_max_sq), F(0.f));
    const Mask<F> xy_limited = xy_norm > xy_max;
    const F s = F(1.f) / xy_norm;
    thr_sp.x = select(xy_limited, thr_sp.x * s * xy_max, thr_sp.x);
    thr_sp.y = select(xy_limited, thr_sp.y * s * xy_max, thr_sp.y);
    // Tracking anti-windup for the horizontal integrator while the output saturates.
    const F k = F(kOneG) / g_.hover_thrust;
    const detail::V2<F> produced{thr_sp.x * k, thr_sp.y * k};
    const F arw = F(2.f) / g_.vel_p.x;
    const Mask<F> saturated =
        acc_sp.x * acc_sp.x + acc_sp.y * acc_sp.y > produced.x * produced.x + produced.y * produced.y;
    const detail::V2<F> limited = detail::select_v2(saturated, produced, detail::V2<F>{acc_sp.x, acc_sp.y});
    vel_error.x = vel_error.x - arw * (acc_sp.x - limited.x);
    vel_error.y = vel_error.y - arw * (acc_sp.y - limited.y);
    vel_error = detail::zero_if_nan(vel_error);
    integral_ = integral_ + emult(vel_error, g_.vel_i) * dt;

    out = thrust_to_attitude(thr_sp, select(finite_of(sp.yaw), sp.yaw, F(0.f)));
    out.yaw_rate = select(finite_of(sp.yaw_rate), sp.yaw_rate, F(0.f));
    return all_finite(acc_sp) && all_finite(thr_sp);
  }

  Vec3<F> integral() const { return integral_; }
  const PositionGainsOf<F>& gains() const { return g_; }

 private:
  Vec3<F> acceleration_to_thrust(Vec3<F> acc_sp) const {
    F fz = -kOneG;
    fz = select(g_.decouple_acceleration, fz, fz + acc_sp.z);
    Vec3<F> body_z = normalized(Vec3<F>{-acc_sp.x, -acc_sp.y, -fz});
    body_z = limit_tilt(body_z, g_.tilt_max);
    const F thrust_ned_z = acc_sp.z * (g_.hover_thrust / F(kOneG)) - g_.hover_thrust;
    const F cos_ned_body = dot(Vec3<F>{F(0.f), F(0.f), F(1.f)}, body_z);
    const F collective = fmin_of(thrust_ned_z / cos_ned_body, -fmax_of(g_.thr_min, F(1e-3f)));
    return body_z * collective;
  }

  PositionGainsOf<F> g_;
  AlphaFilterOf<F> vel_lpf_[3];
  AlphaFilterOf<F> veld_lpf_[3];
  Vec3<F> integral_;
};
using PositionController = PositionControllerOf<float>;

}  // namespace quadtune::px4
