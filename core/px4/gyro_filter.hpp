#pragma once
// PX4's angular-velocity pipeline per axis (docs/px4.md#gyro): a second-order Butterworth
// low-pass on the rate, the difference of successive filtered samples as angular
// acceleration, and a first-order low-pass on that (the D term's input). Generic over the
// float type F (float, or Lanes<W, float>: one filter per lane, each with its own cutoff).
#include <cmath>

#include "core/px4/float_math.hpp"

namespace quadtune::px4 {

/// Second-order Butterworth low-pass in direct form II; a pass-through when the cutoff is not
/// in (0, f_s/2).
template <class F>
class Butterworth2Of {
 public:
  Butterworth2Of() = default;
  Butterworth2Of(F sample_hz, F cutoff_hz) {
    pass_ = !(cutoff_hz > F(0.f)) || !(cutoff_hz < sample_hz / F(2.f));
    const F fr = sample_hz / cutoff_hz;
    const F ohm = tan_of(F(kPi) / fr);
    // A constant the compiler folds, as it does in PX4's own build.
    const float two_cos = 2.f * std::cos(kPi / 4.f);
    const F c = F(1.f) + F(two_cos) * ohm + ohm * ohm;
    const F b0 = ohm * ohm / c;
    b0_ = select(pass_, F(1.f), b0);
    b1_ = select(pass_, F(0.f), F(2.f) * b0);
    b2_ = select(pass_, F(0.f), b0);
    a1_ = select(pass_, F(0.f), F(2.f) * (ohm * ohm - F(1.f)) / c);
    a2_ = select(pass_, F(0.f), (F(1.f) - F(two_cos) * ohm + ohm * ohm) / c);
  }
  F apply(F x) {
    const F d0 = x - d1_ * a1_ - d2_ * a2_;
    const F y = d0 * b0_ + d1_ * b1_ + d2_ * b2_;
    // A pass-through's state is never read.
    d2_ = d1_;
    d1_ = d0;
    return select(pass_, x, y);
  }
  F b0() const { return b0_; }
  F a1() const { return a1_; }
  F a2() const { return a2_; }

 private:
  F b0_ = 1.f, b1_ = 0.f, b2_ = 0.f, a1_ = 0.f, a2_ = 0.f;
  F d1_ = 0.f, d2_ = 0.f;
  Mask<F> pass_ = mask_all<F>(true);
};
using Butterworth2 = Butterworth2Of<float>;

/// First-order low-pass s <- s + alpha (x - s) (PX4's AlphaFilter), state from 0.
template <class F>
class AlphaFilterOf {
 public:
  AlphaFilterOf() = default;
  explicit AlphaFilterOf(F alpha) : alpha_(alpha) {}
  /// alpha = dt / (tau + dt), tau = 1 / (2 pi f_c); alpha = 1 (no filtering) when the cutoff
  /// is not in (0, f_s/2).
  static F alpha_for(F sample_interval, F cutoff_hz) {
    const Mask<F> off = !(cutoff_hz > F(0.f)) || !(cutoff_hz < F(0.5f) / sample_interval);
    const F tau = F(1.f) / (F(6.28318531f) * cutoff_hz);
    return select(off, F(1.f), sample_interval / (tau + sample_interval));
  }
  F update(F x) {
    state_ = state_ + alpha_ * (x - state_);
    return state_;
  }
  F state() const { return state_; }
  F alpha() const { return alpha_; }

 private:
  F alpha_ = 1.f;
  F state_ = 0.f;
};
using AlphaFilter = AlphaFilterOf<float>;

/// One axis of the pipeline: rate low-pass, difference, D-term low-pass.
template <class F>
class GyroAxisFilterOf {
 public:
  GyroAxisFilterOf() = default;
  GyroAxisFilterOf(F sample_hz, F rate_cutoff_hz, F dterm_cutoff_hz, F inverse_dt)
      : rate_(sample_hz, rate_cutoff_hz),
        dterm_(AlphaFilterOf<F>::alpha_for(F(1.f) / sample_hz, dterm_cutoff_hz)),
        inverse_dt_(inverse_dt) {}
  void sample(F raw) {
    rate_out_ = rate_.apply(raw);
    accel_out_ = dterm_.update((rate_out_ - previous_) * inverse_dt_);
    previous_ = rate_out_;
  }
  F rate() const { return rate_out_; }
  F acceleration() const { return accel_out_; }

 private:
  Butterworth2Of<F> rate_;
  AlphaFilterOf<F> dterm_;
  F inverse_dt_ = 0.f;
  F previous_ = 0.f;
  F rate_out_ = 0.f, accel_out_ = 0.f;
};
using GyroAxisFilter = GyroAxisFilterOf<float>;

}  // namespace quadtune::px4
