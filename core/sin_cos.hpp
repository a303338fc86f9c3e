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
#include <cmath>

#include "core/simd/lanes.hpp"

namespace quadtune {

template <class T>
struct SinCosOf {
  T s;  ///< sin x
  T c;  ///< cos x
};
using SinCos = SinCosOf<double>;

namespace detail {

// The kernel on |x| in (2^-27, pi/4]; T is double or a two-lane vector of doubles, so the
// two forms run the same operations in the same order (bit-identical lane by lane).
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
  const T rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const T rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const T hz = 0.5 * z, one_minus_hz = 1.0 - hz;
  s = x + z * x * (S1 + z * rs);
  c = one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * rc);
}

constexpr double kQuarterPi = 0.78539816339744830962;
inline bool in_kernel_range(double ax) { return ax <= kQuarterPi && ax >= 0x1p-27; }

}  // namespace detail

inline SinCos sin_cos(double x) {
  const double ax = std::abs(x);
  if (!(ax <= detail::kQuarterPi)) return {std::sin(x), std::cos(x)};
  if (ax < 0x1p-27) return {x, 1.0};  // correctly rounded there; keeps sin(-0) = -0
  SinCos r;
  detail::sin_cos_kernel(x, r.s, r.c);
  return r;
}

/// sin_cos of two angles at once, in the two lanes of one SSE register: equal bit for bit to
/// two sin_cos calls, for about the cost of one (roll and pitch are always taken together).
inline void sin_cos2(double x0, double x1, SinCos& r0, SinCos& r1) {
  if (!(detail::in_kernel_range(std::abs(x0)) && detail::in_kernel_range(std::abs(x1)))) {
    r0 = sin_cos(x0);
    r1 = sin_cos(x1);
    return;
  }
  using V2 = double __attribute__((vector_size(16)));
  V2 s, c;
  detail::sin_cos_kernel(V2{x0, x1}, s, c);
  r0 = {s[0], c[0]};
  r1 = {s[1], c[1]};
}

/// sin_cos lane by lane: the kernel for every lane, then the scalar form for the lanes outside
/// its range (so each lane is sin_cos of its own angle, bit for bit).
template <int W>
inline SinCosOf<Lanes<W>> sin_cos(Lanes<W> x) {
  const Lanes<W> ax = abs_of(x);
  const LaneMask<W> in = (ax <= Lanes<W>(detail::kQuarterPi)) & (ax >= Lanes<W>(0x1p-27));
  SinCosOf<Lanes<W>> r;
  detail::sin_cos_kernel(x, r.s, r.c);
  if (!all(in)) {
    for (int i = 0; i < W; ++i) {
      if (in[i]) continue;
      const SinCos one = sin_cos(x[i]);
      r.s.set(i, one.s);
      r.c.set(i, one.c);
    }
  }
  return r;
}

template <int W>
inline void sin_cos2(Lanes<W> x0, Lanes<W> x1, SinCosOf<Lanes<W>>& r0, SinCosOf<Lanes<W>>& r1) {
  r0 = sin_cos(x0);
  r1 = sin_cos(x1);
}

}  // namespace quadtune
