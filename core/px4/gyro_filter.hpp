#pragma once
// PX4's angular-velocity pipeline per axis (docs/px4.md#gyro): a second-order Butterworth
// low-pass on the rate, the difference of successive filtered samples as angular
// acceleration, and a first-order low-pass on that (the D term's input).
#include <cmath>

#include "core/px4/float_math.hpp"

namespace quadtune::px4 {

/// Second-order Butterworth low-pass in direct form II; a pass-through when the cutoff is not
/// in (0, f_s/2).
class Butterworth2 {
 public:
  Butterworth2() = default;
  Butterworth2(float sample_hz, float cutoff_hz) {
    if (!(cutoff_hz > 0.f) || !(cutoff_hz < sample_hz / 2.f)) return;
    const float fr = sample_hz / cutoff_hz;
    const float ohm = std::tan(kPi / fr);
    const float c = 1.f + 2.f * std::cos(kPi / 4.f) * ohm + ohm * ohm;
    b0_ = ohm * ohm / c;
    b1_ = 2.f * b0_;
    b2_ = b0_;
    a1_ = 2.f * (ohm * ohm - 1.f) / c;
    a2_ = (1.f - 2.f * std::cos(kPi / 4.f) * ohm + ohm * ohm) / c;
    pass_ = false;
  }
  float apply(float x) {
    if (pass_) return x;
    const float d0 = x - d1_ * a1_ - d2_ * a2_;
    const float y = d0 * b0_ + d1_ * b1_ + d2_ * b2_;
    d2_ = d1_;
    d1_ = d0;
    return y;
  }
  float b0() const { return b0_; }
  float a1() const { return a1_; }
  float a2() const { return a2_; }

 private:
  float b0_ = 1.f, b1_ = 0.f, b2_ = 0.f, a1_ = 0.f, a2_ = 0.f;
  float d1_ = 0.f, d2_ = 0.f;
  bool pass_ = true;
};

/// First-order low-pass s <- s + alpha (x - s) (PX4's AlphaFilter), state from 0.
class AlphaFilter {
 public:
  AlphaFilter() = default;
  explicit AlphaFilter(float alpha) : alpha_(alpha) {}
  /// alpha = dt / (tau + dt), tau = 1 / (2 pi f_c); alpha = 1 (no filtering) when the cutoff
  /// is not in (0, f_s/2).
  static float alpha_for(float sample_interval, float cutoff_hz) {
    if (!(cutoff_hz > 0.f) || !(cutoff_hz < 0.5f / sample_interval)) return 1.f;
    const float tau = 1.f / (6.28318531f * cutoff_hz);
    return sample_interval / (tau + sample_interval);
  }
  float update(float x) {
    state_ = state_ + alpha_ * (x - state_);
    return state_;
  }
  float state() const { return state_; }
  float alpha() const { return alpha_; }

 private:
  float alpha_ = 1.f;
  float state_ = 0.f;
};

/// One axis of the pipeline: rate low-pass, difference, D-term low-pass.
class GyroAxisFilter {
 public:
  GyroAxisFilter() = default;
  GyroAxisFilter(float sample_hz, float rate_cutoff_hz, float dterm_cutoff_hz, float inverse_dt)
      : rate_(sample_hz, rate_cutoff_hz),
        dterm_(AlphaFilter::alpha_for(1.f / sample_hz, dterm_cutoff_hz)),
        inverse_dt_(inverse_dt) {}
  void sample(float raw) {
    rate_out_ = rate_.apply(raw);
    accel_out_ = dterm_.update((rate_out_ - previous_) * inverse_dt_);
    previous_ = rate_out_;
  }
  float rate() const { return rate_out_; }
  float acceleration() const { return accel_out_; }

 private:
  Butterworth2 rate_;
  AlphaFilter dterm_;
  float inverse_dt_ = 0.f;
  float previous_ = 0.f;
  float rate_out_ = 0.f, accel_out_ = 0.f;
};

}  // namespace quadtune::px4
