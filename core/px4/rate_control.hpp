#pragma once
// PX4's body-rate PID (docs/px4.md#rate-controller): K scales P, I and D; the D term acts on the
// filtered angular acceleration, not on the error; the integrator stops winding in a direction
// the allocator reports saturated, fades out for errors near 400 deg/s, and is clamped; the yaw
// torque is low-passed. Generic over the float type F (float, or Lanes<W, float>).
#include <cmath>

#include "core/px4/float_math.hpp"
#include "core/px4/gyro_filter.hpp"

namespace quadtune::px4 {

template <class F>
struct RateGainsOf {
  Vec3<F> p, i, d, ff;   ///< already multiplied by K (FF is not)
  Vec3<F> integrator_limit;
  F yaw_torque_cutoff_hz = 2.f;
};
using RateGains = RateGainsOf<float>;

template <class F>
class RateControllerOf {
 public:
  RateControllerOf() = default;
  RateControllerOf(const RateGainsOf<F>& gains, F nominal_dt)
      : g_(gains), yaw_lpf_(AlphaFilterOf<F>::alpha_for(nominal_dt, gains.yaw_torque_cutoff_hz)) {}

  /// What the allocator's newest status says of each axis (unallocated torque and whether the
  /// torque was achieved); applied at the next update.
  void set_saturation(Mask<F> achieved, Vec3<F> unallocated) {
    for (int a = 0; a < 3; ++a) {
      const Mask<F> pos = unallocated[a] > F(kFltEpsilon);
      sat_pos_[a] = !achieved && pos;
      sat_neg_[a] = !achieved && !pos && unallocated[a] < F(-kFltEpsilon);
    }
  }

  /// One tick: the torque setpoint (normalised) from the rates setpoint and the filtered rate
  /// and angular acceleration.
  Vec3<F> update(Vec3<F> rate_sp, Vec3<F> rate, Vec3<F> angular_accel, F dt) {
    const Vec3<F> e = rate_sp - rate;
    Vec3<F> torque = emult(g_.p, e) + integral_ - emult(g_.d, angular_accel) + emult(g_.ff, rate_sp);
    for (int a = 0; a < 3; ++a) {
      F ei = e[a];
      ei = select(sat_pos_[a], fmin_of(ei, F(0.f)), ei);
      ei = select(sat_neg_[a], fmax_of(ei, F(0.f)), ei);
      // The integrator fades out for large errors, where it would only wind up.
      F fade = ei / radians(F(400.f));
      fade = fmax_of(F(0.f), F(1.f) - fade * fade);
      const F next = integral_[a] + fade * g_.i[a] * ei * dt;
      integral_[a] = select(finite_of(next), clamp_limit(next, g_.integrator_limit[a]), integral_[a]);
    }
    torque.z = yaw_lpf_.update(torque.z);
    for (int a = 0; a < 3; ++a) torque[a] = select(finite_of(torque[a]), torque[a], F(0.f));
    return torque;
  }

  Vec3<F> integral() const { return integral_; }

 private:
  static F clamp_limit(F v, F lim) { return select(v < -lim, -lim, select(v > lim, lim, v)); }

  RateGainsOf<F> g_;
  AlphaFilterOf<F> yaw_lpf_;
  Vec3<F> integral_;
  Mask<F> sat_pos_[3] = {mask_all<F>(false), mask_all<F>(false), mask_all<F>(false)};
  Mask<F> sat_neg_[3] = {mask_all<F>(false), mask_all<F>(false), mask_all<F>(false)};
};
using RateController = RateControllerOf<float>;

}  // namespace quadtune::px4
