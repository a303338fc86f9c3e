#pragma once
// PX4's position and velocity cascade (docs/px4.md#position-controller): position P to a
// velocity setpoint, velocity PID in acceleration units, acceleration to a thrust vector with a
// tilt limit, thrust priority for the vertical axis, and the anti-windups; then the attitude
// setpoint that points the thrust axis and keeps the yaw.
#include <cmath>
#include <limits>

#include "core/px4/float_math.hpp"
#include "core/px4/gyro_filter.hpp"

namespace quadtune::px4 {

struct PositionGains {
  V3 pos_p;                      ///< MPC_XY_P, MPC_XY_P, MPC_Z_P
  V3 vel_p, vel_i, vel_d;        ///< MPC_{XY,Z}_VEL_{P,I,D}_ACC
  float vel_max_xy = 12.f, vel_max_up = 3.f, vel_max_down = 1.5f;
  float tilt_max = 0.7853982f;   ///< [rad]
  float thr_min = 0.12f, thr_max = 1.f, thr_xy_margin = 0.3f;
  float hover_thrust = 0.5f;
  bool decouple_acceleration = true;
  float vel_lp_alpha = 1.f;      ///< MPC_VEL_LP's filter at the loop rate (1: none)
  float veld_lp_alpha = 1.f;     ///< MPC_VELD_LP's filter
};

/// PX4's trajectory setpoint in float32; NaN entries are absent.
struct SetpointF {
  V3 position, velocity, acceleration;
  float yaw = 0.f, yaw_rate = 0.f;
};

struct AttitudeSetpoint {
  Q4 q_d;
  float yaw_rate = 0.f;
  float thrust = 0.f;  ///< collective |T_sp|, the body thrust setpoint is (0, 0, -thrust)
};

namespace detail {
inline bool finite(float v) { return std::isfinite(v); }
/// v_sp = ff + p per axis, where an absent (NaN) term does not count.
inline V3 add_if_finite(V3 setpoint, V3 addition) {
  V3 r = setpoint;
  for (int a = 0; a < 3; ++a) {
    if (!finite(addition[a])) continue;
    r[a] = finite(setpoint[a]) ? setpoint[a] + addition[a] : addition[a];
  }
  return r;
}
inline V3 zero_if_nan(V3 v) {
  for (int a = 0; a < 3; ++a)
    if (std::isnan(v[a])) v[a] = 0.f;
  return v;
}
struct V2 {
  float x = 0.f, y = 0.f;
};
inline float norm2(V2 v) { return std::sqrt(v.x * v.x + v.y * v.y); }
}  // namespace detail

/// Limit a + b to a norm m, giving a (the position term) priority over b (the feed-forward).
inline detail::V2 constrain_xy(detail::V2 a, detail::V2 b, float m) {
  using detail::norm2;
  using detail::V2;
  const V2 s{a.x + b.x, a.y + b.y};
  if (norm2(s) <= m) return s;
  const float na = norm2(a);
  if (na >= m) return {a.x * (1.f / na) * m, a.y * (1.f / na) * m};
  const V2 d{b.x - a.x, b.y - a.y};
  if (norm2(d) < 0.001f) return {a.x * (1.f / na) * m, a.y * (1.f / na) * m};
  if (na < 0.001f) {
    const float nb = norm2(b);
    return {b.x * (1.f / nb) * m, b.y * (1.f / nb) * m};
  }
  const float nb = norm2(b);
  const V2 u{b.x * (1.f / nb), b.y * (1.f / nb)};
  const float mu = u.x * a.x + u.y * a.y;
  const float c = (a.x * a.x + a.y * a.y) - m * m;
  const float s2 = -mu + std::sqrt(mu * mu - c);
  return {a.x + u.x * s2, a.y + u.y * s2};
}

/// Tilt the unit vector `body` towards +z (NED up is -z: the world unit is e_z) so that its
/// angle from e_z is at most max_angle. Float32 quantises the angle (docs/px4.md#float32).
inline V3 limit_tilt(V3 body, float max_angle) {
  const V3 k{0.f, 0.f, 1.f};
  const float d = dot(body, k);
  float angle = std::acos(d);
  angle = std::fmin(angle, max_angle);
  V3 rejection = body - d * k;
  if (norm_squared(rejection) < kFltEpsilon) rejection.x = 1.f;
  return std::cos(angle) * k + std::sin(angle) * normalized(rejection);
}

/// The attitude whose body z axis is -thrust and whose heading is yaw.
inline AttitudeSetpoint thrust_to_attitude(V3 thrust, float yaw) {
  V3 body_z = -thrust;
  if (norm_squared(body_z) < kFltEpsilon) body_z.z = 1.f;
  body_z = normalized(body_z);
  const V3 y_c{-std::sin(yaw), std::cos(yaw), 0.f};
  V3 body_x = cross(y_c, body_z);
  if (body_z.z < 0.f) body_x = -body_x;
  if (std::fabs(body_z.z) < 0.000001f) body_x = {0.f, 0.f, 1.f};
  body_x = normalized(body_x);
  const V3 body_y = cross(body_z, body_x);
  M3 R;
  for (int i = 0; i < 3; ++i) {
    R[i][0] = body_x[i];
    R[i][1] = body_y[i];
    R[i][2] = body_z[i];
  }
  AttitudeSetpoint sp;
  sp.q_d = quaternion_of(R);
  sp.thrust = norm(thrust);
  return sp;
}

class PositionController {
 public:
  PositionController() = default;
  explicit PositionController(const PositionGains& g)
      : g_(g), vel_lpf_{AlphaFilter(g.vel_lp_alpha), AlphaFilter(g.vel_lp_alpha), AlphaFilter(g.vel_lp_alpha)},
        veld_lpf_{AlphaFilter(g.veld_lp_alpha), AlphaFilter(g.veld_lp_alpha), AlphaFilter(g.veld_lp_alpha)} {}

  /// One position tick with the measured position and velocity (NED); false when PX4 would
  /// report the update as failed (a non-finite acceleration or thrust).
  bool update(V3 position, V3 velocity, const SetpointF& sp, float dt, AttitudeSetpoint& out) {
    // State filtering: the velocity low-pass and the derivative of the filtered velocity.
    V3 vel;
    V3 vel_dot;
    for (int a = 0; a < 3; ++a) {
      const float prev = vel_lpf_[a].state();
      vel[a] = vel_lpf_[a].update(velocity[a]);
      vel_dot[a] = veld_lpf_[a].update((vel[a] - prev) / dt);
    }
    // Position P.
    const V3 vel_sp_pos = emult(sp.position - position, g_.pos_p);
    V3 vel_sp = detail::add_if_finite(sp.velocity, vel_sp_pos);
    const V3 vp = detail::zero_if_nan(vel_sp_pos);
    const detail::V2 xy = constrain_xy({vp.x, vp.y}, {vel_sp.x - vp.x, vel_sp.y - vp.y}, g_.vel_max_xy);
    vel_sp.x = xy.x;
    vel_sp.y = xy.y;
    vel_sp.z = clampf(vel_sp.z, -g_.vel_max_up, g_.vel_max_down);

    // Velocity PID.
    integral_.z = clampf(integral_.z, -kOneG, kOneG);
    V3 vel_error = vel_sp - vel;
    const V3 acc_pid = emult(vel_error, g_.vel_p) + integral_ - emult(vel_dot, g_.vel_d);
    const V3 acc_sp = detail::add_if_finite(sp.acceleration, acc_pid);
    V3 thr_sp = acceleration_to_thrust(acc_sp);

    const float thr_min = std::fmax(g_.thr_min, 1e-3f);
    if ((thr_sp.z >= -thr_min && vel_error.z >= 0.f) || (thr_sp.z <= -g_.thr_max && vel_error.z <= 0.f))
      vel_error.z = 0.f;
    // Thrust priority: vertical first, with a horizontal margin.
    const float xy_norm = std::sqrt(thr_sp.x * thr_sp.x + thr_sp.y * thr_sp.y);
    const float thr_max_sq = g_.thr_max * g_.thr_max;
    const float allocated_xy = std::fmin(xy_norm, g_.thr_xy_margin);
    const float z_max_sq = thr_max_sq - allocated_xy * allocated_xy;
    thr_sp.z = std::fmax(thr_sp.z, -std::sqrt(z_max_sq));
    const float xy_max_sq = thr_max_sq - thr_sp.z * thr_sp.z;
    const float xy_max = xy_max_sq > 0.f ? std::sqrt(xy_max_sq) : 0.f;
    if (xy_norm > xy_max) {
      const float s = 1.f / xy_norm;
      thr_sp.x = thr_sp.x * s * xy_max;
      thr_sp.y = thr_sp.y * s * xy_max;
    }
    // Tracking anti-windup for the horizontal integrator while the output saturates.
    const float k = kOneG / g_.hover_thrust;
    const detail::V2 produced{thr_sp.x * k, thr_sp.y * k};
    const float arw = 2.f / g_.vel_p.x;
    const bool saturated = acc_sp.x * acc_sp.x + acc_sp.y * acc_sp.y > produced.x * produced.x + produced.y * produced.y;
    const detail::V2 limited = saturated ? produced : detail::V2{acc_sp.x, acc_sp.y};
    vel_error.x = vel_error.x - arw * (acc_sp.x - limited.x);
    vel_error.y = vel_error.y - arw * (acc_sp.y - limited.y);
    vel_error = detail::zero_if_nan(vel_error);
    integral_ = integral_ + emult(vel_error, g_.vel_i) * dt;

    out = thrust_to_attitude(thr_sp, std::isfinite(sp.yaw) ? sp.yaw : 0.f);
    out.yaw_rate = std::isfinite(sp.yaw_rate) ? sp.yaw_rate : 0.f;
    return all_finite(acc_sp) && all_finite(thr_sp);
  }

  V3 integral() const { return integral_; }
  const PositionGains& gains() const { return g_; }

 private:
  V3 acceleration_to_thrust(V3 acc_sp) const {
    float fz = -kOneG;
    if (!g_.decouple_acceleration) fz = fz + acc_sp.z;
    V3 body_z = normalized(V3{-acc_sp.x, -acc_sp.y, -fz});
    body_z = limit_tilt(body_z, g_.tilt_max);
    const float thrust_ned_z = acc_sp.z * (g_.hover_thrust / kOneG) - g_.hover_thrust;
    const float cos_ned_body = dot(V3{0.f, 0.f, 1.f}, body_z);
    const float collective = std::fmin(thrust_ned_z / cos_ned_body, -std::fmax(g_.thr_min, 1e-3f));
    return body_z * collective;
  }

  PositionGains g_;
  AlphaFilter vel_lpf_[3];
  AlphaFilter veld_lpf_[3];
  V3 integral_;
};

}  // namespace quadtune::px4
