#pragma once
// PX4's body-rate PID (docs/px4.md#rate-controller): K scales P, I and D; the D term acts on the
// filtered angular acceleration, not on the error; the integrator stops winding in a direction
// the allocator reports saturated, fades out for errors near 400 deg/s, and is clamped; the yaw
// torque is low-passed.
#include <cmath>

#include "core/px4/float_math.hpp"
#include "core/px4/gyro_filter.hpp"

namespace quadtune::px4 {

struct RateGains {
  V3 p, i, d, ff;   ///< already multiplied by K (FF is not)
  V3 integrator_limit;
  float yaw_torque_cutoff_hz = 2.f;
};

class RateController {
 public:
  RateController() = default;
  RateController(const RateGains& gains, float nominal_dt)
      : g_(gains), yaw_lpf_(AlphaFilter::alpha_for(nominal_dt, gains.yaw_torque_cutoff_hz)) {}

  /// What the allocator's newest status says of each axis (unallocated torque and whether the
  /// torque was achieved); applied at the next update.
  void set_saturation(bool achieved, V3 unallocated) {
    for (int a = 0; a < 3; ++a) {
      sat_pos_[a] = !achieved && unallocated[a] > kFltEpsilon;
      sat_neg_[a] = !achieved && !(unallocated[a] > kFltEpsilon) && unallocated[a] < -kFltEpsilon;
    }
  }

  /// One tick: the torque setpoint (normalised) from the rates setpoint and the filtered rate
  /// and angular acceleration.
  V3 update(V3 rate_sp, V3 rate, V3 angular_accel, float dt) {
    const V3 e = rate_sp - rate;
    V3 torque = emult(g_.p, e) + integral_ - emult(g_.d, angular_accel) + emult(g_.ff, rate_sp);
    for (int a = 0; a < 3; ++a) {
      float ei = e[a];
      if (sat_pos_[a]) ei = std::fmin(ei, 0.f);
      if (sat_neg_[a]) ei = std::fmax(ei, 0.f);
      // The integrator fades out for large errors, where it would only wind up.
      float fade = ei / radians(400.f);
      fade = std::fmax(0.f, 1.f - fade * fade);
      const float next = integral_[a] + fade * g_.i[a] * ei * dt;
      if (std::isfinite(next)) integral_[a] = clamp_limit(next, g_.integrator_limit[a]);
    }
    torque.z = yaw_lpf_.update(torque.z);
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(torque[a])) torque[a] = 0.f;
    return torque;
  }

  V3 integral() const { return integral_; }

 private:
  static float clamp_limit(float v, float lim) { return v < -lim ? -lim : (v > lim ? lim : v); }

  RateGains g_;
  AlphaFilter yaw_lpf_;
  V3 integral_;
  bool sat_pos_[3] = {false, false, false};
  bool sat_neg_[3] = {false, false, false};
};

}  // namespace quadtune::px4
