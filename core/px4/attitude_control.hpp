#pragma once
// PX4's quaternion attitude P (docs/px4.md#attitude-controller): tilt first, yaw weighted. The
// desired attitude is split into the shortest rotation that brings the thrust axis to its
// setpoint and a remaining yaw rotation, of which only the fraction MC_YAW_WEIGHT is kept; the
// yaw gain is divided by that weight so that the yaw response keeps its speed. Generic over
// the float type F (float, or Lanes<W, float>).
#include <cmath>

#include "core/px4/float_math.hpp"

namespace quadtune::px4 {

template <class F>
struct AttitudeGainsOf {
  Vec3<F> p;             ///< MC_ROLL_P, MC_PITCH_P, MC_YAW_P
  F yaw_weight = 0.4f;
  Vec3<F> rate_max;      ///< [rad/s]
};
using AttitudeGains = AttitudeGainsOf<float>;

template <class F>
class AttitudeControllerOf {
 public:
  AttitudeControllerOf() = default;
  explicit AttitudeControllerOf(const AttitudeGainsOf<F>& g) : rate_max_(g.rate_max) {
    gain_ = g.p;
    yaw_w_ = clampf(g.yaw_weight, 0.f, 1.f);
    gain_.z = select(yaw_w_ > F(1e-4f), g.p.z / yaw_w_, gain_.z);
  }

  void set_setpoint(Quat<F> q_d, F yaw_rate_ff) {
    setpoint_ = normalized(q_d);
    yaw_rate_ff_ = yaw_rate_ff;
  }
  Quat<F> setpoint() const { return setpoint_; }

  /// The rates setpoint [rad/s] for the attitude q.
  Vec3<F> update(Quat<F> q) const {
    Quat<F> qd = setpoint_;
    const Vec3<F> ez = dcm_z(q);
    const Vec3<F> ez_d = dcm_z(qd);
    Quat<F> q_red = shortest_rotation(ez, ez_d);
    // The thrust axes nearly opposite: the reduced rotation is ill-defined, take the full one.
    const Mask<F> opposite = abs_of(q_red.x) > F(1.f - 1e-5f) || abs_of(q_red.y) > F(1.f - 1e-5f);
    q_red = select(opposite, qd, q_red * q);
    Quat<F> q_mix = canonical(inverse(q_red) * qd);
    q_mix.w = clampf(q_mix.w, -1.f, 1.f);
    q_mix.z = clampf(q_mix.z, -1.f, 1.f);
    qd = q_red * Quat<F>{cos_of(yaw_w_ * acos_of(q_mix.w)), F(0.f), F(0.f), sin_of(yaw_w_ * asin_of(q_mix.z))};
    const Quat<F> qe = canonical(inverse(q) * qd);
    const Vec3<F> eq{F(2.f) * qe.x, F(2.f) * qe.y, F(2.f) * qe.z};
    Vec3<F> rate_sp = emult(eq, gain_);
    rate_sp = select(finite_of(yaw_rate_ff_), rate_sp + dcm_z(inverse(q)) * yaw_rate_ff_, rate_sp);
    for (int a = 0; a < 3; ++a) {
      const F lim = rate_max_[a];
      rate_sp[a] = clampf(rate_sp[a], -lim, lim);
    }
    return rate_sp;
  }

  /// The rotation from u to v built half-way: (u.v + |u||v|, u x v), normalised; for opposite
  /// vectors, a half turn about an axis orthogonal to u.
  static Quat<F> shortest_rotation(Vec3<F> u, Vec3<F> v) {
    const Vec3<F> c = cross(u, v);
    const F d = dot(u, v);
    const Mask<F> opposite = norm(c) < F(1e-5f) && d < F(0.f);
    // The coordinate axis least aligned with u.
    const Vec3<F> a{abs_of(u.x), abs_of(u.y), abs_of(u.z)};
    const Mask<F> by_x = a.x < a.y && a.x < a.z;
    const Mask<F> by_y = !(a.x < a.y) && a.y < a.z;
    const Vec3<F> axis{select(by_x, F(1.f), F(0.f)), select(by_y, F(1.f), F(0.f)),
                       select(by_x || by_y, F(0.f), F(1.f))};
    const Vec3<F> c_half_turn = cross(u, axis);
    Quat<F> q;
    q.w = select(opposite, F(0.f), d + sqrt_of(norm_squared(u) * norm_squared(v)));
    q.x = select(opposite, c_half_turn.x, c.x);
    q.y = select(opposite, c_half_turn.y, c.y);
    q.z = select(opposite, c_half_turn.z, c.z);
    return normalized(q);
  }

 private:
  Vec3<F> gain_;
  F yaw_w_ = 0.4f;
  Vec3<F> rate_max_;
  Quat<F> setpoint_;
  F yaw_rate_ff_ = 0.f;
};
using AttitudeController = AttitudeControllerOf<float>;

}  // namespace quadtune::px4
