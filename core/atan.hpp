#pragma once
// atan for the outer loops' attitude command, one code for double and for lanes
// (core/lanes.hpp), so that each lane gives the scalar path's bits on every target.
//
// The algorithm and coefficients are fdlibm's s_atan.c (Sun Microsystems, 1993), error below
// 1 ulp: |x| is reduced to |t| < 7/16 by one of four argument transforms chosen by interval,
//   [7/16, 11/16):  t = (2x - 1) / (2 + x),    atan x = atan(1/2) + atan t
//   [11/16, 19/16): t = (x - 1) / (x + 1),     atan x = pi/4     + atan t
//   [19/16, 39/16): t = (x - 3/2) / (1 + 3/2 x), atan x = atan(3/2) + atan t
//   [39/16, inf]:   t = -1 / x,                atan x = pi/2     + atan t
// and atan t is an odd polynomial of degree 23, split into even and odd parts of z = t^2.
// fdlibm branches on the interval; here every lane computes the same sequence and the
// interval only selects constants, so it vectorises. The branches' results are reproduced
// exactly: the transforms are fdlibm's expressions, the untransformed case divides by 1 (exact)
// and adds through the same formula with atan_hi = atan_lo = 0, which rounds as fdlibm's
// x - x (s1 + s2) does, and odd symmetry is applied by negation (exact). It is to replace
// std::atan, whose result depends on the C library; the two differ in the last bit for a
// fraction of arguments (tests/core/atan_test.cpp).
//
// For float and Lanes<W, float> it is the same sequence in float (every constant is T(c), which
// is c itself for double, so the double operations are unchanged), with the coefficients
// rounded to float and atan's value at each interval's point split into a float hi and lo:
// within 1 ulp of the correctly rounded atan, one ulp off for 5 % of arguments in
// [7/16, 39/16) and under 0.5 % elsewhere (tests/core/lanes_float_test.cpp).
#include <cmath>

#include "core/lanes.hpp"

namespace quadtune {

template <class T>
inline T atan_kernel(T x) {
  constexpr double atanhi[4] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                9.82793723247329054082e-01, 1.57079632679489655800e+00};
  constexpr double atanlo[4] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                1.39033110312309984516e-17, 6.12323399573676603587e-17};
  constexpr double aT0 = 3.33333333333329318027e-01, aT1 = -1.99999999998764832476e-01,
                   aT2 = 1.42857142725034663711e-01, aT3 = -1.11111104054623557880e-01,
                   aT4 = 9.09088713343650656196e-02, aT5 = -7.69187620504482999495e-02,
                   aT6 = 6.66107313738753120669e-02, aT7 = -5.83357013379057348645e-02,
                   aT8 = 4.97687799461593236017e-02, aT9 = -3.65315727442169155270e-02,
                   aT10 = 1.62858201153657823623e-02;
  const T one(1.0), zero(0.0);
  const T a = abs_of(x);
  const MaskOf<T> i0 = a >= T(0.4375), i1 = a >= T(0.6875), i2 = a >= T(1.1875),
                  i3 = a >= T(2.4375);
  // num / den of the interval's transform (a / 1 below 7/16).
  T num = select(i0, T(T(2.0) * a - one), a);
  T den = select(i0, T(T(2.0) + a), one);
  num = select(i1, T(a - one), num);
  den = select(i1, T(a + one), den);
  num = select(i2, T(a - T(1.5)), num);
  den = select(i2, T(one + T(1.5) * a), den);
  num = select(i3, T(-1.0), num);
  den = select(i3, a, den);
  const T t = num / den;
  // atan of the interval's point as hi + lo in T's precision: hi rounded to S, and lo what
  // that rounding dropped plus fdlibm's lo. For double that is fdlibm's pair bit for bit
  // (hi - hi = 0); for float, lo carries the half ulp that float(hi) loses, which would
  // otherwise put every third result beyond |x| = 7/16 an ulp off.
  using S = decltype(lane(x, 0));
  auto hi_of = [&](int k) { return T(static_cast<S>(atanhi[k])); };
  auto lo_of = [&](int k) {
    return T(static_cast<S>((atanhi[k] - static_cast<S>(atanhi[k])) + atanlo[k]));
  };
  T hi = select(i0, hi_of(0), zero), lo = select(i0, lo_of(0), zero);
  hi = select(i1, hi_of(1), hi);
  lo = select(i1, lo_of(1), lo);
  hi = select(i2, hi_of(2), hi);
  lo = select(i2, lo_of(2), lo);
  hi = select(i3, hi_of(3), hi);
  lo = select(i3, lo_of(3), lo);

  const T z = t * t, w = z * z;
  const T s1 =
      z * (T(aT0) + w * (T(aT2) + w * (T(aT4) + w * (T(aT6) + w * (T(aT8) + w * T(aT10))))));
  const T s2 = w * (T(aT1) + w * (T(aT3) + w * (T(aT5) + w * (T(aT7) + w * T(aT9)))));
  const T r = hi - ((t * (s1 + s2) - lo) - t);
  // |x| < 2^-27 (and +-0): atan x = x, as fdlibm returns; NaN propagates through r.
  return select(a < T(0x1p-27), x, select(x < zero, T(-r), r));
}

/// The closed loop's atan: the kernel above for double, float and their lanes alike (the C
/// library's atan picks its code by the CPU at run time, and differs from this in the last bit
/// for a fraction of arguments, tests/core/atan_test.cpp).
inline double atan_of(double x) { return atan_kernel(x); }
inline float atan_of(float x) { return atan_kernel(x); }
template <int W, class S>
inline Lanes<W, S> atan_of(Lanes<W, S> x) {
  return atan_kernel(x);
}

}  // namespace quadtune
