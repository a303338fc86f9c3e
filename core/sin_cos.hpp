#pragma once
// sin and cos of one angle together, inline, for the simulation's hot path: attitude angles
// and yaw references stay well inside [-pi/4, pi/4], where two short polynomials give both
// (the kernels of fdlibm, Sun Microsystems 1993, whose coefficients these are):
//
//   z = x^2
//   sin x = x + x z (S1 + z (S2 + z (S3 + z (S4 + z (S5 + z S6)))))       |err| < 2^-58 rel.
//   cos x = 1 - z/2 + z^2 (C1 + z (C2 + ... + z^5 C6)),  summed as
//           w + (((1 - w) - z/2) + z r),  w = 1 - z/2                      (recovers the
//           rounding error of 1 - z/2, which matters where z/2 is not small)
//
// Both results are within 1 ulp of the correctly rounded value (tests/sin_cos_test.cpp
// checks against the C library; they differ from glibc's in the last bit for about 2 % of
// arguments). Outside [-pi/4, pi/4], or for NaN and infinities, std::sin and std::cos are
// used. glibc's sincos costs about twice as much: range checks, a table and a switch of the
// rounding mode for every call.
//
// float and Lanes<W, float> run the same kernel in float (every constant is T(c): c itself for
// double, so the double operations are unchanged), with the range test against pi/4 rounded
// to float and std::sin / std::cos of float outside it; the coefficients rounded to float keep
// the result within 1 ulp of the correctly rounded sin and cos (tests/core/lanes_float_test.cpp).
#include <cmath>

#include "core/lanes.hpp"

namespace quadtune {

template <class T>
struct SinCosOf {
  T s;  ///< sin x
  T c;  ///< cos x
};
using SinCos = SinCosOf<double>;

namespace detail {

// The kernel on |x| in (2^-27, pi/4]; T is double, float or lanes of them, so the scalar and
// the lane forms run the same operations in the same order (bit-identical lane by lane).
template <class T>
inline void sin_cos_kernel(T x, T& s, T& c) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const T z = x * x, w = z * z;
  // Split Horner chains: shorter dependency chains, the same polynomials.
  const T rs = T(S2) + z * (T(S3) + z * T(S4)) + z * w * (T(S5) + z * T(S6));
  const T rc =
      z * (T(C1) + z * (T(C2) + z * T(C3))) + w * w * (T(C4) + z * (T(C5) + z * T(C6)));
  const T hz = T(0.5) * z, one_minus_hz = T(1.0) - hz;
  s = x + z * x * (T(S1) + z * rs);
  c = one_minus_hz + (((T(1.0) - one_minus_hz) - hz) + z * rc);
}

constexpr double kQuarterPi = 0.78539816339744830962;
inline bool in_kernel_range(double ax) { return ax <= kQuarterPi && ax >= 0x1p-27; }

/// sin_cos of one double or float (pi/4 rounded to S: for float the bound is a little above
/// pi/4, where the kernel is as accurate, and the float lanes test the same bound).
template <class S>
inline SinCosOf<S> sin_cos_scalar(S x) {
  const S ax = std::abs(x);
  if (!(ax <= S(kQuarterPi))) return {std::sin(x), std::cos(x)};
  if (ax < S(0x1p-27)) return {x, S(1.0)};  // correctly rounded there; keeps sin(-0) = -0
  SinCosOf<S> r;
  sin_cos_kernel(x, r.s, r.c);
  return r;
}

}  // namespace detail

inline SinCos sin_cos(double x) { return detail::sin_cos_scalar(x); }
inline SinCosOf<float> sin_cos(float x) { return detail::sin_cos_scalar(x); }

/// sin_cos of two angles at once, in the two lanes of one SSE register: equal bit for bit to
/// two sin_cos calls, for about the cost of one (roll and pitch are always taken together).
inline void sin_cos2(double x0, double x1, SinCos& r0, SinCos& r1) {
  if (!(detail::in_kernel_range(std::abs(x0)) && detail::in_kernel_range(std::abs(x1)))) {
    r0 = sin_cos(x0);
    r1 = sin_cos(x1);
    return;
  }
  using V2 = Lanes<2>::V;
  Lanes<2> s, c;
  detail::sin_cos_kernel(Lanes<2>::of(V2{x0, x1}), s, c);
  r0 = {s[0], c[0]};
  r1 = {s[1], c[1]};
}

/// Two float sin_cos calls (for a float controller's roll and pitch, written like the double's).
inline void sin_cos2(float x0, float x1, SinCosOf<float>& r0, SinCosOf<float>& r1) {
  r0 = sin_cos(x0);
  r1 = sin_cos(x1);
}

/// sin_cos lane by lane: the kernel for every lane, then the scalar form for the lanes outside
/// its range (so each lane is sin_cos of its own angle, bit for bit).
template <int W, class S>
inline SinCosOf<Lanes<W, S>> sin_cos(Lanes<W, S> x) {
  using L = Lanes<W, S>;
  const L ax = abs_of(x);
  const LaneMask<W, S> in = (ax <= L(detail::kQuarterPi)) & (ax >= L(0x1p-27));
  SinCosOf<L> r;
  detail::sin_cos_kernel(x, r.s, r.c);
  if (!all(in)) {
    for (int i = 0; i < W; ++i) {
      if (in[i]) continue;
      const SinCosOf<S> one = sin_cos(x[i]);
      r.s.set(i, one.s);
      r.c.set(i, one.c);
    }
  }
  return r;
}

template <int W, class S>
inline void sin_cos2(Lanes<W, S> x0, Lanes<W, S> x1, SinCosOf<Lanes<W, S>>& r0,
                     SinCosOf<Lanes<W, S>>& r1) {
  r0 = sin_cos(x0);
  r1 = sin_cos(x1);
}

}  // namespace quadtune
