#pragma once
// The number type of the lane path (docs/model.md#simulations-in-lanes): Lanes<W> holds W
// doubles, one per simulation, and every arithmetic operator acts lane by lane. The closed
// loop (plant, controllers, cost, integrators) is written once over its number type T; with
// T = double it is the scalar path, with T = Lanes<W> it advances W runs in lockstep. For that
// to give each lane exactly the scalar bits, this file gives both types the same functions
// with the same IEEE semantics: select() for branches, sqrt, abs, min/max/clamp in std's
// exact order of comparison, and masks for the flags a branch would set.
//
// Lanes<W, float> is the same for float32 (W floats: Lanes<8, float> fills one AVX2 register),
// for controllers that compute in float as PX4's does while the plant stays double; float
// gets the same free functions, so generic code gives each float lane its T = float bits.
// Its rounding rules, which keep generic code meaning one thing for float and for its lanes:
// - T(c) of a double c rounds c to float as static_cast<float>(c) does (then broadcasts it);
// - only a float converts implicitly: for T = float, `2.0 * a` and `a < 0.1` are computed in
//   double, which lanes of floats cannot mirror, so for Lanes<W, float> they do not compile.
//   Generic code meant for float wraps its constants, T(2.0) * a. (Eigen's scalar-times-matrix
//   is the exception that is safe: it rounds a double factor to the matrix's float scalar,
//   NumTraits::Literal, for Matrix<float> and for Matrix<Lanes<W, float>> alike);
// - to_float() and to_double() convert lane by lane as the scalar casts do (round to nearest
//   even, exact the other way).
//
// Why a compiler vector type and not Highway's Vec: Highway's ops may only be called from
// functions compiled inside its per-target namespace, and the closed loop is Eigen code
// generic over its scalar, whose templates live outside it. GCC's vector extension has no
// such limit: the compiler lowers each Lanes operation to the instructions of the file it is
// compiled in (one AVX-512 instruction for W = 8 in core/simd/lane_kernel_avx512.cpp, two AVX2,
// four SSE). Plain +, -, *, / and sqrt are correctly rounded on every target, and the build
// uses -ffp-contract=off, so no target fuses a multiply-add. Highway chooses the kernel at run
// time (core/simd/lane_dispatch.cpp).
#include <cmath>
#include <cstdint>
#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

// Every lane type and function sits in an inline namespace named after the instruction set
// the including file is compiled for (QUADTUNE_LANE_ISA, set by the per-target kernels,
// core/simd/lane_kernel_*.cpp). So Lanes<8> of the AVX-512 kernel and Lanes<8> of the baseline
// are different types, and every template instantiated with them (the whole closed loop) gets
// its own symbol: the linker can never put one target's copy where another's is called.
#ifndef QUADTUNE_LANE_ISA
#define QUADTUNE_LANE_ISA isa_baseline
#endif

namespace quadtune {
inline namespace QUADTUNE_LANE_ISA {

/// The compiler vector types of W numbers S (double or float) and of their masks, W integers
/// of S's size. Spelt per width: GCC does not apply vector_size with a size that depends on a
/// template parameter.
template <int W, class S = double>
struct LaneVectorTypes;
template <>
struct LaneVectorTypes<2, double> {
  typedef double D __attribute__((vector_size(16)));
  typedef std::int64_t I __attribute__((vector_size(16)));
};
template <>
struct LaneVectorTypes<4, double> {
  typedef double D __attribute__((vector_size(32)));
  typedef std::int64_t I __attribute__((vector_size(32)));
};
template <>
struct LaneVectorTypes<8, double> {
  typedef double D __attribute__((vector_size(64)));
  typedef std::int64_t I __attribute__((vector_size(64)));
};
template <>
struct LaneVectorTypes<2, float> {
  typedef float D __attribute__((vector_size(8)));
  typedef std::int32_t I __attribute__((vector_size(8)));
};
template <>
struct LaneVectorTypes<4, float> {
  typedef float D __attribute__((vector_size(16)));
  typedef std::int32_t I __attribute__((vector_size(16)));
};
template <>
struct LaneVectorTypes<8, float> {
  typedef float D __attribute__((vector_size(32)));
  typedef std::int32_t I __attribute__((vector_size(32)));
};
template <>
struct LaneVectorTypes<16, float> {
  typedef float D __attribute__((vector_size(64)));
  typedef std::int32_t I __attribute__((vector_size(64)));
};

/// W booleans, as the all-ones / all-zeros lanes a vector comparison of Lanes<W, S> returns
/// (64-bit lanes for double, 32-bit for float).
template <int W, class S = double>
struct LaneMask {
  using V = typename LaneVectorTypes<W, S>::I;
  V m;

  static LaneMask none() { return {V{}}; }
  bool operator[](int i) const { return m[i] != 0; }
  void set(int i, bool b) { m[i] = b ? -1 : 0; }
  friend LaneMask operator&(LaneMask a, LaneMask b) { return {a.m & b.m}; }
  friend LaneMask operator|(LaneMask a, LaneMask b) { return {a.m | b.m}; }
  friend LaneMask operator~(LaneMask a) { return {~a.m}; }
  // Lane-wise logic with bool's spelling, so generic code reads the same for both types
  // (both sides are always evaluated, as they are for bool masks in that code).
  friend LaneMask operator&&(LaneMask a, LaneMask b) { return {a.m & b.m}; }
  friend LaneMask operator||(LaneMask a, LaneMask b) { return {a.m | b.m}; }
  friend LaneMask operator!(LaneMask a) { return {~a.m}; }
  LaneMask& operator|=(LaneMask b) { m |= b.m; return *this; }
};

/// W numbers S, one per simulation; S is double (the default: Lanes<W> is W doubles) or float.
template <int W, class S = double>
struct Lanes {
  static_assert(std::is_same_v<S, double> || std::is_same_v<S, float>,
                "Lanes hold doubles or floats");
  using V = typename LaneVectorTypes<W, S>::D;
  using Element = S;  // not "Scalar": Eigen reads a nested Scalar as the mark of one of its expressions
  static constexpr int width = W;
  V v;

  Lanes() = default;
  /// Broadcast: x - 0 keeps -0 and NaN. Implicit for double lanes, as a double literal mixes
  /// with a double; explicit for float lanes, where it rounds x as static_cast<float> does.
  explicit(!std::is_same_v<S, double>) Lanes(double x) : v(static_cast<S>(x) - V{}) {}
  /// Float lanes broadcast a float implicitly, and nothing else (see the top of this file).
  template <class F>
    requires(std::is_same_v<S, float> && std::is_same_v<F, float>)
  Lanes(F x) : v(x - V{}) {}
  static Lanes of(V x) {
    Lanes r;
    r.v = x;
    return r;
  }
  S operator[](int i) const { return v[i]; }
  void set(int i, S x) { v[i] = x; }

  friend Lanes operator+(Lanes a, Lanes b) { return of(a.v + b.v); }
  friend Lanes operator-(Lanes a, Lanes b) { return of(a.v - b.v); }
  friend Lanes operator*(Lanes a, Lanes b) { return of(a.v * b.v); }
  friend Lanes operator/(Lanes a, Lanes b) { return of(a.v / b.v); }
  friend Lanes operator-(Lanes a) { return of(-a.v); }
  Lanes& operator+=(Lanes b) { v += b.v; return *this; }
  Lanes& operator-=(Lanes b) { v -= b.v; return *this; }
  Lanes& operator*=(Lanes b) { v *= b.v; return *this; }
  Lanes& operator/=(Lanes b) { v /= b.v; return *this; }

  friend LaneMask<W, S> operator<(Lanes a, Lanes b) { return {a.v < b.v}; }
  friend LaneMask<W, S> operator>(Lanes a, Lanes b) { return {a.v > b.v}; }
  friend LaneMask<W, S> operator<=(Lanes a, Lanes b) { return {a.v <= b.v}; }
  friend LaneMask<W, S> operator>=(Lanes a, Lanes b) { return {a.v >= b.v}; }
  friend LaneMask<W, S> operator==(Lanes a, Lanes b) { return {a.v == b.v}; }
  friend LaneMask<W, S> operator!=(Lanes a, Lanes b) { return {a.v != b.v}; }
};

/// The mask type of T's comparisons: bool for double and float.
template <class T>
using MaskOf = decltype(T{} < T{});

// --- The same functions on double, float and their Lanes --------------------------------

inline double select(bool m, double a, double b) { return m ? a : b; }
inline float select(bool m, float a, float b) { return m ? a : b; }
template <int W, class S>
inline Lanes<W, S> select(LaneMask<W, S> m, Lanes<W, S> a, Lanes<W, S> b) {
  return Lanes<W, S>::of(m.m ? a.v : b.v);
}
inline bool select(bool m, bool a, bool b) { return m ? a : b; }
template <int W, class S>
inline LaneMask<W, S> select(LaneMask<W, S> m, LaneMask<W, S> a, LaneMask<W, S> b) {
  return {m.m ? a.m : b.m};
}

inline bool any(bool m) { return m; }
template <int W, class S>
inline bool any(LaneMask<W, S> m) {
  for (int i = 0; i < W; ++i)
    if (m.m[i]) return true;
  return false;
}
inline bool all(bool m) { return m; }
template <int W, class S>
inline bool all(LaneMask<W, S> m) {
  for (int i = 0; i < W; ++i)
    if (!m.m[i]) return false;
  return true;
}
inline bool lane_not(bool m) { return !m; }
template <int W, class S>
inline LaneMask<W, S> lane_not(LaneMask<W, S> m) {
  return ~m;
}

/// std::max's exact rule, (a < b) ? b : a, so NaN and signed zeros land as they do there.
inline double max_of(double a, double b) { return std::max(a, b); }
inline float max_of(float a, float b) { return std::max(a, b); }
template <int W, class S>
inline Lanes<W, S> max_of(Lanes<W, S> a, Lanes<W, S> b) {
  return select(a < b, b, a);
}
/// std::min's exact rule, (b < a) ? b : a.
inline double min_of(double a, double b) { return std::min(a, b); }
inline float min_of(float a, float b) { return std::min(a, b); }
template <int W, class S>
inline Lanes<W, S> min_of(Lanes<W, S> a, Lanes<W, S> b) {
  return select(b < a, b, a);
}
/// std::clamp's exact rule, v < lo ? lo : (hi < v ? hi : v).
template <class T>
inline T clamp_of(T v, T lo, T hi) {
  return select(v < lo, lo, select(hi < v, hi, v));
}

inline double abs_of(double x) { return std::abs(x); }
inline float abs_of(float x) { return std::abs(x); }
template <int W, class S>
inline Lanes<W, S> abs_of(Lanes<W, S> x) {
  // Clear the sign bit, as fabs does (so abs(-0) = +0 and NaN stays NaN).
  using I = typename LaneMask<W, S>::V;
  using Bits = std::conditional_t<std::is_same_v<S, double>, std::int64_t, std::int32_t>;
  I bits;
  std::memcpy(&bits, &x.v, sizeof bits);
  bits &= ~(I{} + std::numeric_limits<Bits>::min());  // the sign bit alone
  Lanes<W, S> r;
  std::memcpy(&r.v, &bits, sizeof bits);
  return r;
}

inline double sqrt_of(double x) { return std::sqrt(x); }
inline float sqrt_of(float x) { return std::sqrt(x); }
template <int W, class S>
inline Lanes<W, S> sqrt_of(Lanes<W, S> x) {
  // Correctly rounded on every target; the compiler turns the loop into one vector sqrt.
  Lanes<W, S> r;
  for (int i = 0; i < W; ++i) {
    if constexpr (std::is_same_v<S, float>)
      r.v[i] = __builtin_sqrtf(x.v[i]);
    else
      r.v[i] = __builtin_sqrt(x.v[i]);
  }
  return r;
}

/// Finite (neither NaN nor infinite), lane by lane.
inline bool finite_of(double x) { return std::isfinite(x); }
inline bool finite_of(float x) { return std::isfinite(x); }
template <int W, class S>
inline LaneMask<W, S> finite_of(Lanes<W, S> x) {
  return (x - x) == Lanes<W, S>(0.0);
}

/// Lane i of a number or a mask; the scalar types have one lane.
inline double lane(double x, int) { return x; }
inline float lane(float x, int) { return x; }
inline bool lane(bool m, int) { return m; }
template <int W, class S>
inline S lane(Lanes<W, S> x, int i) {
  return x.v[i];
}
template <int W, class S>
inline bool lane(LaneMask<W, S> m, int i) {
  return m[i];
}

// --- double <-> float, lane by lane ------------------------------------------------------

/// Rounds to the nearest float (ties to even; overflow to +-inf, NaN stays NaN), as
/// static_cast<float> does: the vector conversion is the same IEEE operation per lane.
inline float to_float(double x) { return static_cast<float>(x); }
inline float to_float(float x) { return x; }
template <int W>
inline Lanes<W, float> to_float(Lanes<W, double> x) {
  return Lanes<W, float>::of(__builtin_convertvector(x.v, typename Lanes<W, float>::V));
}
template <int W>
inline Lanes<W, float> to_float(Lanes<W, float> x) {
  return x;
}
/// Exact.
inline double to_double(float x) { return static_cast<double>(x); }
inline double to_double(double x) { return x; }
template <int W>
inline Lanes<W, double> to_double(Lanes<W, float> x) {
  return Lanes<W, double>::of(__builtin_convertvector(x.v, typename Lanes<W, double>::V));
}
template <int W>
inline Lanes<W, double> to_double(Lanes<W, double> x) {
  return x;
}
/// A mask for the other number type's lanes (bool is the mask of both scalars).
inline bool to_float(bool m) { return m; }
inline bool to_double(bool m) { return m; }
template <int W>
inline LaneMask<W, float> to_float(LaneMask<W, double> m) {
  return {__builtin_convertvector(m.m, typename LaneMask<W, float>::V)};  // -1 stays -1
}
template <int W>
inline LaneMask<W, double> to_double(LaneMask<W, float> m) {
  return {__builtin_convertvector(m.m, typename LaneMask<W, double>::V)};
}

/// The float type beside a number type, and the double one: float for double, Lanes<W, float>
/// for Lanes<W> (the same lane count), and back.
template <class T>
using FloatOf = decltype(to_float(std::declval<T>()));
template <class T>
using DoubleOf = decltype(to_double(std::declval<T>()));

/// A counter per lane (how many samples a run scored, how many were infeasible, ...).
template <int W>
struct LaneCount {
  long v[W] = {};
  long operator[](int i) const { return v[i]; }
};
template <class T>
struct CountTypeOf {
  using type = long;
};
template <int W, class S>
struct CountTypeOf<Lanes<W, S>> {
  using type = LaneCount<W>;
};
template <class T>
using CountOf = typename CountTypeOf<T>::type;

/// Adds one to each lane's counter where m is set (counts per run, as the scalar path's ++).
inline void count_if(long& counter, bool m) { counter += m ? 1 : 0; }
template <int W, class S>
inline void count_if(LaneCount<W>& counter, LaneMask<W, S> m) {
  for (int i = 0; i < W; ++i) counter.v[i] += m.m[i] ? 1 : 0;
}
inline long lane(long c, int) { return c; }
template <int W>
inline long lane(const LaneCount<W>& c, int i) {
  return c.v[i];
}

/// How many runs a number type carries: 1 for double and float, W for Lanes<W, S>.
template <class T>
inline constexpr int lane_count = 1;
template <int W, class S>
inline constexpr int lane_count<Lanes<W, S>> = W;

/// Lane i of a number or a mask set to v (the scalar types have one lane).
inline void set_lane(double& x, int, double v) { x = v; }
inline void set_lane(float& x, int, float v) { x = v; }
inline void set_lane(bool& m, int, bool v) { m = v; }
template <int W, class S>
inline void set_lane(Lanes<W, S>& x, int i, S v) {
  x.set(i, v);
}
template <int W, class S>
inline void set_lane(LaneMask<W, S>& m, int i, bool v) {
  m.set(i, v);
}

// Found by argument-dependent lookup from Eigen's numext::sqrt/abs (norm(), cwiseSqrt()).
template <int W, class S>
inline Lanes<W, S> sqrt(Lanes<W, S> x) {
  return sqrt_of(x);
}
template <int W, class S>
inline Lanes<W, S> abs(Lanes<W, S> x) {
  return abs_of(x);
}

}  // namespace QUADTUNE_LANE_ISA
}  // namespace quadtune

namespace Eigen {

template <int W, class S>
struct NumTraits<quadtune::Lanes<W, S>> : GenericNumTraits<S> {
  using Real = quadtune::Lanes<W, S>;
  using NonInteger = quadtune::Lanes<W, S>;
  using Nested = quadtune::Lanes<W, S>;
  using Literal = S;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};

// S x Lanes<W, S> in Eigen expressions (a scalar factor times a lane vector) gives Lanes:
// double with double lanes, float with float lanes. Eigen rounds any other factor to Literal
// first (a double factor of a float-lane matrix to float, as for a Matrix<float>).
template <int W, class S, typename Op>
struct ScalarBinaryOpTraits<quadtune::Lanes<W, S>, S, Op> {
  using ReturnType = quadtune::Lanes<W, S>;
};
template <int W, class S, typename Op>
struct ScalarBinaryOpTraits<S, quadtune::Lanes<W, S>, Op> {
  using ReturnType = quadtune::Lanes<W, S>;
};

}  // namespace Eigen
