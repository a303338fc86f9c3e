#pragma once
// The number type of the lane path (docs/model.md#simulations-in-lanes): Lanes<W> holds W
// doubles, one per simulation, and every arithmetic operator acts lane by lane. The closed
// loop (plant, controllers, cost, integrators) is written once over its number type T; with
// T = double it is the scalar path, with T = Lanes<W> it advances W runs in lockstep. For that
// to give each lane exactly the scalar bits, this file gives both types the same functions
// with the same IEEE semantics: select() for branches, sqrt, abs, min/max/clamp in std's
// exact order of comparison, and masks for the flags a branch would set.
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

/// The compiler vector types of W doubles and W 64-bit masks. Spelt per width: GCC does not
/// apply vector_size with a size that depends on a template parameter.
template <int W>
struct LaneVectorTypes;
template <>
struct LaneVectorTypes<2> {
  typedef double D __attribute__((vector_size(16)));
  typedef std::int64_t I __attribute__((vector_size(16)));
};
template <>
struct LaneVectorTypes<4> {
  typedef double D __attribute__((vector_size(32)));
  typedef std::int64_t I __attribute__((vector_size(32)));
};
template <>
struct LaneVectorTypes<8> {
  typedef double D __attribute__((vector_size(64)));
  typedef std::int64_t I __attribute__((vector_size(64)));
};

/// W booleans, as the all-ones / all-zeros 64-bit lanes a vector comparison returns.
template <int W>
struct LaneMask {
  using V = typename LaneVectorTypes<W>::I;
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

template <int W>
struct Lanes {
  using V = typename LaneVectorTypes<W>::D;
  static constexpr int width = W;
  V v;

  Lanes() = default;
  /// Broadcast (implicit, as a double literal mixes with a double): x - 0 keeps -0 and NaN.
  Lanes(double x) : v(x - V{}) {}
  static Lanes of(V x) {
    Lanes r;
    r.v = x;
    return r;
  }
  double operator[](int i) const { return v[i]; }
  void set(int i, double x) { v[i] = x; }

  friend Lanes operator+(Lanes a, Lanes b) { return of(a.v + b.v); }
  friend Lanes operator-(Lanes a, Lanes b) { return of(a.v - b.v); }
  friend Lanes operator*(Lanes a, Lanes b) { return of(a.v * b.v); }
  friend Lanes operator/(Lanes a, Lanes b) { return of(a.v / b.v); }
  friend Lanes operator-(Lanes a) { return of(-a.v); }
  Lanes& operator+=(Lanes b) { v += b.v; return *this; }
  Lanes& operator-=(Lanes b) { v -= b.v; return *this; }
  Lanes& operator*=(Lanes b) { v *= b.v; return *this; }
  Lanes& operator/=(Lanes b) { v /= b.v; return *this; }

  friend LaneMask<W> operator<(Lanes a, Lanes b) { return {a.v < b.v}; }
  friend LaneMask<W> operator>(Lanes a, Lanes b) { return {a.v > b.v}; }
  friend LaneMask<W> operator<=(Lanes a, Lanes b) { return {a.v <= b.v}; }
  friend LaneMask<W> operator>=(Lanes a, Lanes b) { return {a.v >= b.v}; }
  friend LaneMask<W> operator==(Lanes a, Lanes b) { return {a.v == b.v}; }
  friend LaneMask<W> operator!=(Lanes a, Lanes b) { return {a.v != b.v}; }
};

/// The mask type of T's comparisons: bool for double.
template <class T>
using MaskOf = decltype(T{} < T{});

// --- The same functions on double and on Lanes ------------------------------------------

inline double select(bool m, double a, double b) { return m ? a : b; }
template <int W>
inline Lanes<W> select(LaneMask<W> m, Lanes<W> a, Lanes<W> b) {
  return Lanes<W>::of(m.m ? a.v : b.v);
}
inline bool select(bool m, bool a, bool b) { return m ? a : b; }
template <int W>
inline LaneMask<W> select(LaneMask<W> m, LaneMask<W> a, LaneMask<W> b) {
  return {m.m ? a.m : b.m};
}

inline bool any(bool m) { return m; }
template <int W>
inline bool any(LaneMask<W> m) {
  for (int i = 0; i < W; ++i)
    if (m.m[i]) return true;
  return false;
}
inline bool all(bool m) { return m; }
template <int W>
inline bool all(LaneMask<W> m) {
  for (int i = 0; i < W; ++i)
    if (!m.m[i]) return false;
  return true;
}
inline bool lane_not(bool m) { return !m; }
template <int W>
inline LaneMask<W> lane_not(LaneMask<W> m) {
  return ~m;
}

/// std::max's exact rule, (a < b) ? b : a, so NaN and signed zeros land as they do there.
inline double max_of(double a, double b) { return std::max(a, b); }
template <int W>
inline Lanes<W> max_of(Lanes<W> a, Lanes<W> b) {
  return select(a < b, b, a);
}
/// std::min's exact rule, (b < a) ? b : a.
inline double min_of(double a, double b) { return std::min(a, b); }
template <int W>
inline Lanes<W> min_of(Lanes<W> a, Lanes<W> b) {
  return select(b < a, b, a);
}
/// std::clamp's exact rule, v < lo ? lo : (hi < v ? hi : v).
template <class T>
inline T clamp_of(T v, T lo, T hi) {
  return select(v < lo, lo, select(hi < v, hi, v));
}

inline double abs_of(double x) { return std::abs(x); }
template <int W>
inline Lanes<W> abs_of(Lanes<W> x) {
  // Clear the sign bit, as fabs does (so abs(-0) = +0 and NaN stays NaN).
  using I = typename LaneMask<W>::V;
  I bits;
  std::memcpy(&bits, &x.v, sizeof bits);
  bits &= ~(I{} + static_cast<std::int64_t>(0x8000000000000000ull));
  Lanes<W> r;
  std::memcpy(&r.v, &bits, sizeof bits);
  return r;
}

inline double sqrt_of(double x) { return std::sqrt(x); }
template <int W>
inline Lanes<W> sqrt_of(Lanes<W> x) {
  // Correctly rounded on every target; the compiler turns the loop into one vector sqrt.
  Lanes<W> r;
  for (int i = 0; i < W; ++i) r.v[i] = __builtin_sqrt(x.v[i]);
  return r;
}

/// Finite (neither NaN nor infinite), lane by lane.
inline bool finite_of(double x) { return std::isfinite(x); }
template <int W>
inline LaneMask<W> finite_of(Lanes<W> x) {
  return (x - x) == Lanes<W>(0.0);
}

/// Lane i of a number or a mask; the scalar types have one lane.
inline double lane(double x, int) { return x; }
inline bool lane(bool m, int) { return m; }
template <int W>
inline double lane(Lanes<W> x, int i) {
  return x.v[i];
}
template <int W>
inline bool lane(LaneMask<W> m, int i) {
  return m[i];
}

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
template <int W>
struct CountTypeOf<Lanes<W>> {
  using type = LaneCount<W>;
};
template <class T>
using CountOf = typename CountTypeOf<T>::type;

/// Adds one to each lane's counter where m is set (counts per run, as the scalar path's ++).
inline void count_if(long& counter, bool m) { counter += m ? 1 : 0; }
template <int W>
inline void count_if(LaneCount<W>& counter, LaneMask<W> m) {
  for (int i = 0; i < W; ++i) counter.v[i] += m.m[i] ? 1 : 0;
}
inline long lane(long c, int) { return c; }
template <int W>
inline long lane(const LaneCount<W>& c, int i) {
  return c.v[i];
}

// Found by argument-dependent lookup from Eigen's numext::sqrt/abs (norm(), cwiseSqrt()).
template <int W>
inline Lanes<W> sqrt(Lanes<W> x) {
  return sqrt_of(x);
}
template <int W>
inline Lanes<W> abs(Lanes<W> x) {
  return abs_of(x);
}

}  // namespace QUADTUNE_LANE_ISA
}  // namespace quadtune

namespace Eigen {

template <int W>
struct NumTraits<quadtune::Lanes<W>> : GenericNumTraits<double> {
  using Real = quadtune::Lanes<W>;
  using NonInteger = quadtune::Lanes<W>;
  using Nested = quadtune::Lanes<W>;
  using Literal = double;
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

// double x Lanes in Eigen expressions (a scalar factor times a lane vector) gives Lanes.
template <int W, typename Op>
struct ScalarBinaryOpTraits<quadtune::Lanes<W>, double, Op> {
  using ReturnType = quadtune::Lanes<W>;
};
template <int W, typename Op>
struct ScalarBinaryOpTraits<double, quadtune::Lanes<W>, Op> {
  using ReturnType = quadtune::Lanes<W>;
};

}  // namespace Eigen
