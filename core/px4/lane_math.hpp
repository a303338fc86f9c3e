#pragma once
// The few functions the px4 cascade needs beyond core/lanes.hpp, with one meaning for a float or
// double and for their lanes (docs/model.md#simulations-in-lanes): C's fmin and fmax (the
// laws clamp with them, and unlike std::min they return the other operand for a NaN), isnan,
// and libm's transcendental functions applied lane by lane, so that every lane gets glibc's
// bits, as the scalar path and PX4 do (the laws call them at most at the gyro rate, and a
// vector approximation would round differently).
#include <cmath>
#include <type_traits>

#include "core/lanes.hpp"

namespace quadtune::px4 {

/// The mask of a number type's comparisons (bool for float and double).
template <class T>
using Mask = MaskOf<T>;

/// A mask of T's lanes all set to b.
template <class T>
inline Mask<T> mask_all(bool b) {
  if constexpr (std::is_same_v<Mask<T>, bool>) {
    return b;
  } else {
    Mask<T> m = Mask<T>::none();
    return b ? ~m : m;
  }
}

// C's fmax and fmin as glibc computes them on x86-64 (a test pins the bits): the other operand
// for one NaN, and for operands that compare equal (+0 and -0) fmax returns its second and
// fmin its first.
inline float fmax_of(float a, float b) { return std::fmax(a, b); }
inline double fmax_of(double a, double b) { return std::fmax(a, b); }
template <int W, class S>
inline Lanes<W, S> fmax_of(Lanes<W, S> a, Lanes<W, S> b) {
  return select(a > b, a, select(b != b, a, b));
}
inline float fmin_of(float a, float b) { return std::fmin(a, b); }
inline double fmin_of(double a, double b) { return std::fmin(a, b); }
template <int W, class S>
inline Lanes<W, S> fmin_of(Lanes<W, S> a, Lanes<W, S> b) {
  return select(b < a, b, select(a != a, b, a));
}
/// PX4's constrain as the laws write it, fmin(fmax(v, lo), hi); the bounds may be constants.
template <class F>
inline F clampf(F v, std::type_identity_t<F> lo, std::type_identity_t<F> hi) {
  return fmin_of(fmax_of(v, lo), hi);
}

inline bool is_nan_of(float x) { return std::isnan(x); }
inline bool is_nan_of(double x) { return std::isnan(x); }
template <int W, class S>
inline LaneMask<W, S> is_nan_of(Lanes<W, S> x) {
  return x != x;
}

/// f applied to each lane of x (to x itself for a scalar).
template <class T, class Fn>
inline T each_lane(T x, Fn f) {
  if constexpr (lane_count<T> == 1 && std::is_arithmetic_v<T>) {
    return f(x);
  } else {
    T r;
    for (int i = 0; i < lane_count<T>; ++i) r.set(i, f(x[i]));
    return r;
  }
}

template <class T>
inline T acos_of(T x) {
  return each_lane(x, [](auto v) { return std::acos(v); });
}
template <class T>
inline T asin_of(T x) {
  return each_lane(x, [](auto v) { return std::asin(v); });
}
template <class T>
inline T cos_of(T x) {
  return each_lane(x, [](auto v) { return std::cos(v); });
}
template <class T>
inline T sin_of(T x) {
  return each_lane(x, [](auto v) { return std::sin(v); });
}
template <class T>
inline T tan_of(T x) {
  return each_lane(x, [](auto v) { return std::tan(v); });
}

}  // namespace quadtune::px4
