#pragma once
// atan for the outer loops' attitude command, one code for double and for lanes
// (core/simd/lanes.hpp), so that each lane gives the scalar path's bits on every target.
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
#include <cmath>

#include "core/simd/lanes.hpp"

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
  T num = select(i0, T(2.0 * a - one), a);
  T den = select(i0, T(2.0 + a), one);
  num = select(i1, T(a - one), num);
  den = select(i1, T(a + one), den);
  num = select(i2, T(a - 1.5), num);
  den = select(i2, T(one + 1.5 * a), den);
  num = select(i3, T(-1.0), num);
  den = select(i3, a, den);
  const T t = num / den;
  T hi = select(i0, T(atanhi[0]), zero), lo = select(i0, T(atanlo[0]), zero);
  hi = select(i1, T(atanhi[1]), hi);
  lo = select(i1, T(atanlo[1]), lo);
  hi = select(i2, T(atanhi[2]), hi);
  lo = select(i2, T(atanlo[2]), lo);
  hi = select(i3, T(atanhi[3]), hi);
  lo = select(i3, T(atanlo[3]), lo);

  const T z = t * t, w = z * z;
  const T s1 = z * (aT0 + w * (aT2 + w * (aT4 + w * (aT6 + w * (aT8 + w * aT10)))));
  const T s2 = w * (aT1 + w * (aT3 + w * (aT5 + w * (aT7 + w * aT9))));
  const T r = hi - ((t * (s1 + s2) - lo) - t);
  // |x| < 2^-27 (and +-0): atan x = x, as fdlibm returns; NaN propagates through r.
  return select(a < T(0x1p-27), x, select(x < zero, T(-r), r));
}

/// The closed loop's atan: the kernel above for double and for lanes alike (the C library's
/// atan picks its code by the CPU at run time, and differs from this in the last bit for a
/// fraction of arguments, tests/core/atan_test.cpp).
inline double atan_of(double x) { return atan_kernel(x); }
template <int W>
inline Lanes<W> atan_of(Lanes<W> x) {
  return atan_kernel(x);
}

}  // namespace quadtune
