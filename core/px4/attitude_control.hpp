#pragma once
// PX4's quaternion attitude P (docs/px4.md#attitude-controller): tilt first, yaw weighted. The
// desired attitude is split into the shortest rotation that brings the thrust axis to its
// setpoint and a remaining yaw rotation, of which only the fraction MC_YAW_WEIGHT is kept; the
// yaw gain is divided by that weight so that the yaw response keeps its speed.
#include <cmath>

#include "core/px4/float_math.hpp"

namespace quadtune::px4 {

struct AttitudeGains {
  V3 p;             ///< MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  float yaw_weight = 0.4f;
  V3 rate_max;      ///< [rad/s]
};

class AttitudeController {
 public:
  AttitudeController() = default;
  explicit AttitudeController(const AttitudeGains& g) : rate_max_(g.rate_max) {
    gain_ = g.p;
    yaw_w_ = clampf(g.yaw_weight, 0.f, 1.f);
    if (yaw_w_ > 1e-4f) gain_.z = g.p.z / yaw_w_;
  }

  void set_setpoint(Q4 q_d, float yaw_rate_ff) {
    setpoint_ = normalized(q_d);
    yaw_rate_ff_ = yaw_rate_ff;
  }
  Q4 setpoint() const { return setpoint_; }

  /// The rates setpoint [rad/s] for the attitude q.
  V3 update(Q4 q) const {
    Q4 qd = setpoint_;
    const V3 ez = dcm_z(q);
    const V3 ez_d = dcm_z(qd);
    Q4 q_red = shortest_rotation(ez, ez_d);
    if (std::fabs(q_red.x) > 1.f - 1e-5f || std::fabs(q_red.y) > 1.f - 1e-5f) {
      // The thrust axes are nearly opposite: the reduced rotation is ill-defined, take the full one.
      q_red = qd;
    } else {
      q_red = q_red * q;
    }
    Q4 q_mix = canonical(inverse(q_red) * qd);
    q_mix.w = clampf(q_mix.w, -1.f, 1.f);
    q_mix.z = clampf(q_mix.z, -1.f, 1.f);
    qd = q_red * Q4{std::cos(yaw_w_ * std::acos(q_mix.w)), 0.f, 0.f, std::sin(yaw_w_ * std::asin(q_mix.z))};
    const Q4 qe = canonical(inverse(q) * qd);
    const V3 eq{2.f * qe.x, 2.f * qe.y, 2.f * qe.z};
    V3 rate_sp = emult(eq, gain_);
    if (std::isfinite(yaw_rate_ff_)) rate_sp = rate_sp + dcm_z(inverse(q)) * yaw_rate_ff_;
    for (int a = 0; a < 3; ++a) {
      const float lim = rate_max_[a];
      rate_sp[a] = clampf(rate_sp[a], -lim, lim);
    }
    return rate_sp;
  }

  /// The rotation from u to v built half-way: (u.v + |u||v|, u x v), normalised; for opposite
  /// vectors, a half turn about an axis orthogonal to u.
  static Q4 shortest_rotation(V3 u, V3 v) {
    V3 c = cross(u, v);
    const float d = dot(u, v);
    Q4 q;
    if (norm(c) < 1e-5f && d < 0.f) {
      const V3 a{std::fabs(u.x), std::fabs(u.y), std::fabs(u.z)};
      V3 axis;
      if (a.x < a.y) {
        axis = a.x < a.z ? V3{1.f, 0.f, 0.f} : V3{0.f, 0.f, 1.f};
      } else {
        axis = a.y < a.z ? V3{0.f, 1.f, 0.f} : V3{0.f, 0.f, 1.f};
      }
      q.w = 0.f;
      c = cross(u, axis);
    } else {
      q.w = d + std::sqrt(norm_squared(u) * norm_squared(v));
    }
    q.x = c.x;
    q.y = c.y;
    q.z = c.z;
    return normalized(q);
  }

 private:
  V3 gain_;
  float yaw_w_ = 0.4f;
  V3 rate_max_;
  Q4 setpoint_;
  float yaw_rate_ff_ = 0.f;
};

}  // namespace quadtune::px4
