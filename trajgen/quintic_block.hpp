#pragma once
// The four quintics of one reference segment (x, y, z, psi) evaluated together.
//
// Point-to-point tasks and plans are quintics on every axis, all of one duration, and the
// reference is sampled at every solver stage, three times per step: evaluated one axis at a
// time (a switch on the piece kind, a branch on the half, the derivative coefficients
// 2 c2, 3 c3, ... formed anew) it was a fifth of a whole closed-loop step. Here the four axes
// share the normalised time and the half, the derivative coefficients are formed once, and
// the axes sit side by side in arrays the compiler turns into vector operations.
//
// The arithmetic is QuinticSegment::eval's, operation for operation, so the samples are
// bit-identical to it (tests/quintic_block_test.cpp checks every bit).
#include <array>
#include <optional>

#include "trajgen/quintic.hpp"

namespace quadtune {

/// q, v, a and jerk of the four axes at one time.
struct AxisSamples4 {
  // Left uninitialised: PiecewiseReference::at builds one at every solver stage and always
  // writes all sixteen values, and zeroing them first was a measurable part of the stage.
  std::array<double, 4> q, v, a, j;
};

class QuinticBlock {
 public:
  /// A block for four segments of bitwise equal duration; nullopt otherwise.
  static std::optional<QuinticBlock> from(const std::array<const QuinticSegment*, 4>& axes);

  /// The four axes at local time t, equal bit for bit to each segment's eval(t).
  /// Returns false, writing nothing, outside [0, T] (where the segments clamp): the caller
  /// then evaluates the axes one by one.
  bool eval(double t, AxisSamples4& out) const noexcept {
    if (!(t >= 0.0 && t <= T_)) return false;
    const double inv = inv_T_;
    const double s = t * inv;
    const bool first_half = s <= 0.5;
    const Coefficients& c = first_half ? about_start_ : about_end_;
    const double x = first_half ? s : 1.0 - s;
    const double sign = first_half ? 1.0 : -1.0;  // d/dtau = -d/du about the end
    const double sv = sign * inv, sa = inv * inv, sj = sign * inv * inv * inv;
    const double x5 = x * 5.0, x20 = x * 20.0, x60 = x * 60.0;
    for (int i = 0; i < 4; ++i) {
      out.q[i] = c.q0[i] + x * (c.q1[i] + x * (c.q2[i] + x * (c.q3[i] + x * (c.q4[i] + x * c.q5[i]))));
      out.v[i] = (c.q1[i] + x * (c.c2x2[i] + x * (c.c3x3[i] + x * (c.c4x4[i] + x5 * c.q5[i])))) * sv;
      out.a[i] = (c.c2x2[i] + x * (c.c3x6[i] + x * (c.c4x12[i] + x20 * c.q5[i]))) * sa;
      out.j[i] = (c.c3x6[i] + x * (c.c4x24[i] + x60 * c.q5[i])) * sj;
    }
    return true;
  }

 private:
  // One expansion, axes side by side: q0..q5 the polynomial's coefficients c0..c5, and the
  // multiples of them that eval() forms for the derivatives (v: 2 c2, 3 c3, 4 c4; a: 2 c2,
  // 6 c3, 12 c4; j: 6 c3, 24 c4; the c5 terms are formed as (x k) c5, as eval() does).
  struct Coefficients {
    std::array<double, 4> q0{}, q1{}, q2{}, q3{}, q4{}, q5{};
    std::array<double, 4> c2x2{}, c3x3{}, c3x6{}, c4x4{}, c4x12{}, c4x24{};
  };
  static Coefficients arrange(const std::array<const std::array<double, 6>*, 4>& c);

  double T_ = 1.0;
  double inv_T_ = 1.0;
  Coefficients about_start_;  // in tau = t / T, used for tau <= 1/2
  Coefficients about_end_;    // in u = 1 - tau, used for tau > 1/2
};

}  // namespace quadtune
