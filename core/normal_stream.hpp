#pragma once
// Seeded uniform and normal draws over a number type T: double for one run, Lanes<W>
// (core/lanes.hpp) for W runs, each lane with its own xoshiro256** generator. The generators
// advance together in vector registers (shifts, xors and adds only: x * 5 = (x << 2) + x,
// x * 9 = (x << 3) + x, since AVX2 has no 64-bit multiply), and the transform to normals uses
// only lane-wise IEEE operations and select, so lane i of any width, on any instruction set,
// gives the bits of NormalStreamOf<double> seeded as lane i is.
//
// The generator is Rng's (core/rng.hpp): seed_lane(i, s) gives lane i the state of Rng(s), so
// uniform() and uniform_open0() of lane i equal Rng(s)'s, call for call, bit for bit.
//
// normal_pair() is Box-Muller from u1 = uniform_open0() (in (0, 1], so the log is finite) and
// u2 = uniform(), drawn in that order:
//
//   r = sqrt(-2 log u1),   a = r cos(2 pi u2),   b = r sin(2 pi u2)
//
// with our own log, sin and cos rather than the C library's (which may pick its code by the
// CPU and round differently from one release to the next, and cannot run in lanes):
//
// - log is fdlibm's e_log.c (Sun Microsystems, 1993): x = 2^k (1 + f) with 1 + f in
//   [sqrt(2)/2, sqrt(2)) taken from the bit pattern, s = f / (2 + f), and
//   log x = k ln2_hi - ((hfsq - (s (hfsq + R) + k ln2_lo)) - f) near sqrt(2) (hfsq = f^2 / 2),
//   k ln2_hi - ((s (f - R) - k ln2_lo) - f) elsewhere, R the degree-14 polynomial in s of its
//   Lg1..Lg7. Both forms are computed and one selected. fdlibm's shortcut for |f| < 2^-20 is
//   left out: the general form is as accurate there, and lanes would compute both anyway;
//   with k = 0 the general form rounds as fdlibm's k = 0 form (only a zero's sign could differ,
//   and log 1 = +0 either way). Error below 1 ulp (fdlibm's bound; tests/core/
//   normal_stream_test.cpp measures it against the C library's long double log on 2e6
//   arguments in (0, 1], and it is within 1 ulp of std::log). Domain: positive normal
//   finite x (every u1 is a multiple of 2^-53 in [2^-53, 1]).
// - sin and cos of 2 pi u are reduced in turns, exactly: q = the nearest integer to 4u, and
//   r = u - q/4 in [-1/8, 1/8] has no rounding error (both are multiples of 2^-53), so the angle
//   t = 2 pi r is in [-pi/4, pi/4] with one rounding; fdlibm's kernels of core/sin_cos.hpp
//   (detail::sin_cos_kernel) give sin t and cos t, and q mod 4 picks and negates them. The
//   error is below 2 ulp (t's rounding and 2 pi's, then the kernel's 1 ulp; measured in the
//   test), and sin(2 pi u) near its zeros keeps its relative accuracy, which the
//   unreduced std::sin(2 pi u) loses there.
//
// The statistics of a million normals (mean, variance, skewness, kurtosis, the mass within one
// and beyond three standard deviations, the correlation of a with b) are tested against the
// normal distribution's at about five standard errors; a transform with a wrong constant fails
// them.
//
// Everything is in the lane types' per-instruction-set namespace (core/lanes.hpp says why), so
// each lane kernel gets its own copy of these inline functions.
#include <array>
#include <bit>
#include <cstdint>

#include "core/lanes.hpp"
#include "core/rng.hpp"
#include "core/sin_cos.hpp"

namespace quadtune {
inline namespace QUADTUNE_LANE_ISA {

/// The compiler vector type of W unsigned 64-bit integers (spelt per width, as in lanes.hpp).
template <int W>
struct LaneU64Vector;
template <>
struct LaneU64Vector<2> {
  typedef std::uint64_t U __attribute__((vector_size(16)));
};
template <>
struct LaneU64Vector<4> {
  typedef std::uint64_t U __attribute__((vector_size(32)));
};
template <>
struct LaneU64Vector<8> {
  typedef std::uint64_t U __attribute__((vector_size(64)));
};

/// W unsigned 64-bit integers with the operations a generator needs, lane by lane. A struct
/// around the vector, as Lanes is: a bare vector in a signature has an ABI that depends on the
/// instruction set (GCC warns of it), a struct holding one does not.
template <int W>
struct LaneU64 {
  using V = typename LaneU64Vector<W>::U;
  V v;

  LaneU64() = default;
  /// Broadcast (implicit, as an integer literal mixes with std::uint64_t).
  LaneU64(std::uint64_t x) : v(x + V{}) {}
  static LaneU64 of(V x) {
    LaneU64 r;
    r.v = x;
    return r;
  }
  std::uint64_t operator[](int i) const { return v[i]; }

  friend LaneU64 operator+(LaneU64 a, LaneU64 b) { return of(a.v + b.v); }
  friend LaneU64 operator-(LaneU64 a, LaneU64 b) { return of(a.v - b.v); }
  friend LaneU64 operator&(LaneU64 a, LaneU64 b) { return of(a.v & b.v); }
  friend LaneU64 operator|(LaneU64 a, LaneU64 b) { return of(a.v | b.v); }
  friend LaneU64 operator^(LaneU64 a, LaneU64 b) { return of(a.v ^ b.v); }
  friend LaneU64 operator<<(LaneU64 a, int k) { return of(a.v << k); }
  friend LaneU64 operator>>(LaneU64 a, int k) { return of(a.v >> k); }
  LaneU64& operator^=(LaneU64 b) {
    v ^= b.v;
    return *this;
  }
};

namespace normal_stream_detail {

/// The integer view of T's lanes: U, W unsigned 64-bit integers; the reinterpretations of
/// their bits as T and back; and T's mask from all-ones or all-zero lanes.
template <class T>
struct BitsOf;

template <>
struct BitsOf<double> {
  using U = std::uint64_t;
  static constexpr int width = 1;
  static U bits(double x) { return std::bit_cast<U>(x); }
  static double number(U u) { return std::bit_cast<double>(u); }
  static bool mask(U all_ones_or_zero) { return all_ones_or_zero != 0; }
  /// n < 2^53, exactly (one conversion instruction; the lanes' form gives the same).
  static double from_u53(U n) { return static_cast<double>(n); }
  /// k, a two's complement integer of magnitude below 2^31, exactly.
  static double from_small(U k) { return static_cast<double>(static_cast<std::int64_t>(k)); }
  static void set(U& v, int, std::uint64_t x) { v = x; }
  static std::uint64_t get(U v, int) { return v; }
};

template <int W>
struct BitsOf<Lanes<W>> {
  using U = LaneU64<W>;
  static constexpr int width = W;
  // A cast between compiler vector types of one size reinterprets the bits.
  static U bits(Lanes<W> x) { return U::of((typename U::V)x.v); }
  static Lanes<W> number(U u) { return Lanes<W>::of((typename Lanes<W>::V)u.v); }
  static LaneMask<W> mask(U all_ones_or_zero) {
    return {(typename LaneMask<W>::V)all_ones_or_zero.v};
  }
  // Integer to double without a conversion instruction (AVX2 has none for 64-bit lanes): the
  // integer's bits placed in the mantissa of 2^52 (1.5 2^52 for a signed k), exact.
  static Lanes<W> from_u53(U n) {
    constexpr std::uint64_t kMantissa = 0x000FFFFFFFFFFFFFull, kTwo52 = 0x4330000000000000ull;
    const U low = n & kMantissa, high = n >> 52;  // high is 0 or 1
    const Lanes<W> low_d = number(low | kTwo52) - Lanes<W>(0x1p52);
    const Lanes<W> high_d = number((U(0) - high) & kTwo52);  // 2^52 or +0
    return low_d + high_d;
  }
  static Lanes<W> from_small(U k) {
    return number(k + 0x4338000000000000ull) - Lanes<W>(0x1.8p52);
  }
  static void set(U& v, int i, std::uint64_t x) {
    // Rebuilt whole rather than one element written (which GCC takes for a read of the rest).
    typename U::V w;
    for (int j = 0; j < W; ++j) w[j] = j == i ? x : v.v[j];
    v.v = w;
  }
  static std::uint64_t get(U v, int i) { return v[i]; }
};

/// Natural log of positive normal finite x, fdlibm's e_log.c over T (see the header comment).
template <class T>
inline T log_kernel(T x) {
  using B = BitsOf<T>;
  using U = typename B::U;
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  constexpr double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01,
                   Lg3 = 2.857142874366239149e-01, Lg4 = 2.222219843214978396e-01,
                   Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
                   Lg7 = 1.479819860511658591e-01;
  const U bits = B::bits(x);
  const U high = bits >> 32;  // fdlibm's hx: sign (0 here), exponent, top 20 mantissa bits
  const U hx = high & 0x000FFFFFull;
  // i = 0x100000 when the mantissa is at least sqrt(2): then x/2 is normalised, k is one more.
  const U i = (hx + 0x95F64ull) & 0x100000ull;
  const U k = (high >> 20) - 1023ull + (i >> 20);  // two's complement: k < 0 for x < 1
  const U normalised = ((hx | (i ^ 0x3FF00000ull)) << 32) | (bits & 0xFFFFFFFFull);
  const T f = B::number(normalised) - T(1.0);
  const T s = f / (T(2.0) + f);
  const T dk = B::from_small(k);
  const T z = s * s;
  const T w = z * z;
  const T t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const T t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const T R = t2 + t1;
  // fdlibm's ((hx - 0x6147a) | (0x6b851 - hx)) > 0: both differences non-negative, i.e. the
  // sign bit of their or clear; all ones where it is, from (sign bit) - 1.
  const auto near_sqrt2 = B::mask((((hx - 0x6147Aull) | (0x6B851ull - hx)) >> 63) - 1ull);
  const T hfsq = 0.5 * f * f;
  const T with_hfsq = dk * ln2_hi - ((hfsq - (s * (hfsq + R) + dk * ln2_lo)) - f);
  const T without = dk * ln2_hi - ((s * (f - R) - dk * ln2_lo) - f);
  return select(near_sqrt2, with_hfsq, without);
}

/// sin(2 pi u) and cos(2 pi u) for u = j 2^-53 in [0, 1), as uniform() draws it (the reduction
/// is exact for those; see the header comment).
template <class T>
inline void sin_cos_turns(T u, T& sin_2pi_u, T& cos_2pi_u) {
  using B = BitsOf<T>;
  using U = typename B::U;
  constexpr double kTwoPi = 6.28318530717958647693;
  // 4u + 1.5 2^52 rounds 4u to the nearest integer q (ties to even) and holds q in its low bits.
  const T shifted = T(4.0) * u + T(0x1.8p52);
  const U qbits = B::bits(shifted);
  const T q = shifted - T(0x1.8p52);
  const T r = u - T(0.25) * q;  // exact, in [-1/8, 1/8]
  T s, c;
  detail::sin_cos_kernel(T(r * kTwoPi), s, c);
  // Quadrant q mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s); a sign is the xor of
  // bit 63 (exact, and -0 where the kernel gave +0, as a negation would).
  const auto odd = B::mask(U(0ull) - (qbits & 1ull));
  const U sin_sign = (qbits & 2ull) << 62;
  const U cos_sign = ((qbits + 1ull) & 2ull) << 62;
  sin_2pi_u = B::number(B::bits(select(odd, c, s)) ^ sin_sign);
  cos_2pi_u = B::number(B::bits(select(odd, s, c)) ^ cos_sign);
}

}  // namespace normal_stream_detail

/// W xoshiro256** streams (one for T = double) and their uniform and normal draws.
template <class T>
class NormalStreamOf {
  using B = normal_stream_detail::BitsOf<T>;

 public:
  /// W unsigned 64-bit integers (std::uint64_t for T = double).
  using Bits = typename B::U;
  static constexpr int width = B::width;

  /// Every lane seeded with `seed`, as Rng(seed).
  explicit NormalStreamOf(std::uint64_t seed = 0) {
    for (int i = 0; i < width; ++i) seed_lane(i, seed);
  }

  /// Lane i gets the state of Rng(seed) (splitmix64 of the seed).
  void seed_lane(int i, std::uint64_t seed) { set_lane_state(i, Rng(seed).state()); }
  /// Lane i gets an explicit xoshiro256** state (not all zero).
  void set_lane_state(int i, const Rng::State& state) {
    for (int j = 0; j < 4; ++j) B::set(s_[j], i, state[j]);
  }
  [[nodiscard]] Rng::State lane_state(int i) const {
    return {B::get(s_[0], i), B::get(s_[1], i), B::get(s_[2], i), B::get(s_[3], i)};
  }

  /// The next 64 bits of every lane: Rng::next_u64 lane by lane.
  Bits next_u64() {
    const Bits x5 = (s_[1] << 2) + s_[1];
    const Bits rot = (x5 << 7) | (x5 >> 57);
    const Bits result = (rot << 3) + rot;
    const Bits t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 45) | (s_[3] >> 19);
    return result;
  }

  /// Uniform on [0, 1), 53 random bits (Rng::uniform).
  T uniform() { return B::from_u53(next_u64() >> 11) * T(0x1.0p-53); }
  /// Uniform on (0, 1] (Rng::uniform_open0).
  T uniform_open0() { return (B::from_u53(next_u64() >> 11) + T(1.0)) * T(0x1.0p-53); }

  /// Two independent standard normals per lane from two uniforms (see the header comment).
  void normal_pair(T& a, T& b) {
    const T u1 = uniform_open0();
    const T u2 = uniform();
    const T radius = sqrt_of(T(-2.0 * normal_stream_detail::log_kernel(u1)));
    T s, c;
    normal_stream_detail::sin_cos_turns(u2, s, c);
    a = radius * c;
    b = radius * s;
  }

 private:
  Bits s_[4] = {};
};

}  // namespace QUADTUNE_LANE_ISA
}  // namespace quadtune

