// Lanes<W, float> (core/lanes.hpp): W floats that compute lane by lane exactly as float does —
// every operator and free function, the broadcast of a double constant, the conversions to and
// from double lanes, atan and sin_cos, and generic code written once over the number type — on
// random bit patterns and on the special values (NaN, +-0, +-inf, subnormals, the largest
// floats). "Exactly" is bit for bit, except that two NaNs count as equal: the compiler may swap
// the operands of a commutative operation, which changes only which NaN's payload comes out.
#include <gtest/gtest.h>

#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "core/atan.hpp"
#include "core/lanes.hpp"
#include "core/reductions.hpp"
#include "core/rng.hpp"
#include "core/sin_cos.hpp"
#include "core/types.hpp"

namespace quadtune {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::uint32_t bits_of(float x) {
  std::uint32_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
float float_of_bits(std::uint32_t b) {
  float x = 0;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
double double_of_bits(std::uint64_t b) {
  double x = 0;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

/// Equal bits, or both NaN.
::testing::AssertionResult same(float lane_value, float scalar) {
  if (bits_of(lane_value) == bits_of(scalar) || (std::isnan(lane_value) && std::isnan(scalar)))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << lane_value << " (0x" << std::hex << bits_of(lane_value)
                                       << ") != " << scalar << " (0x" << bits_of(scalar) << ")";
}
::testing::AssertionResult same(double lane_value, double scalar) {
  std::uint64_t a = 0, b = 0;
  std::memcpy(&a, &lane_value, sizeof a);
  std::memcpy(&b, &scalar, sizeof b);
  if (a == b || (std::isnan(lane_value) && std::isnan(scalar)))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << lane_value << " != " << scalar;
}

/// Floats apart, counted along the number line (+0 and -0 are one point).
std::int64_t ulps_apart(float a, float b) {
  auto ordered = [](float x) {
    const auto i = static_cast<std::int64_t>(static_cast<std::int32_t>(bits_of(x)));
    return i < 0 ? std::int64_t{std::numeric_limits<std::int32_t>::min()} - i : i;
  };
  const std::int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}

const std::vector<float>& special_floats() {
  static const std::vector<float> v = {
      0.0f, -0.0f, 1.0f, -1.0f, 0.5f, -2.0f, kInf, -kInf, kNaN, -kNaN,
      std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
      1e-40f, -3e-39f, std::numeric_limits<float>::min(), -std::numeric_limits<float>::min(),
      std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), 1e30f, -3e38f,
      0x1p-27f, -0x1p-28f, 0.78539818f, -0.78539813f, 0.4375f, 0.6875f, 1.1875f, 2.4375f,
      1e-20f, 3.0f, -1e6f};
  return v;
}

/// A mix of special values, random bit patterns (every class of float) and ordinary numbers
/// of random magnitude.
std::vector<float> test_floats(std::uint64_t seed, int n) {
  Rng rng(derive_seed(seed, {0xf1}));
  std::vector<float> v = special_floats();
  for (int i = 0; i < n; ++i) {
    if (i % 3 == 0) {
      v.push_back(float_of_bits(static_cast<std::uint32_t>(rng.next_u64())));
    } else {
      const double mag = std::exp2(-40.0 + 80.0 * rng.uniform());
      v.push_back(static_cast<float>((rng.uniform() < 0.5 ? -mag : mag)));
    }
  }
  return v;
}

template <class P>
class LanesFloat : public ::testing::Test {};
using Widths = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 4>,
                                std::integral_constant<int, 8>, std::integral_constant<int, 16>>;
TYPED_TEST_SUITE(LanesFloat, Widths);

/// Lanes holding v[at], v[at + 1], ... (wrapping around).
template <int W, class S>
Lanes<W, S> load(const std::vector<S>& v, std::size_t at) {
  Lanes<W, S> x;
  for (int i = 0; i < W; ++i) x.set(i, v[(at + static_cast<std::size_t>(i)) % v.size()]);
  return x;
}

TYPED_TEST(LanesFloat, ArithmeticAndComparisonsEqualFloatLaneByLane) {
  constexpr int W = TypeParam::value;
  using L = Lanes<W, float>;
  const std::vector<float> a = test_floats(1, 3000), b = test_floats(2, 3000);
  for (std::size_t at = 0; at < a.size(); at += W) {
    const L x = load<W>(a, at), y = load<W>(b, at + 7);
    const L sum = x + y, diff = x - y, prod = x * y, quot = x / y, neg = -x;
    L acc = x;
    acc += y;
    acc *= x;
    acc -= y;
    acc /= x;
    const LaneMask<W, float> lt = x < y, gt = x > y, le = x <= y, ge = x >= y, eq = x == y,
                             ne = x != y;
    for (int i = 0; i < W; ++i) {
      const float p = x[i], q = y[i];
      SCOPED_TRACE(std::to_string(p) + ", " + std::to_string(q));
      EXPECT_TRUE(same(sum[i], p + q));
      EXPECT_TRUE(same(diff[i], p - q));
      EXPECT_TRUE(same(prod[i], p * q));
      EXPECT_TRUE(same(quot[i], p / q));
      EXPECT_TRUE(same(neg[i], -p));
      float s = p;
      s += q;
      s *= p;
      s -= q;
      s /= p;
      EXPECT_TRUE(same(acc[i], s));
      EXPECT_EQ(lt[i], p < q);
      EXPECT_EQ(gt[i], p > q);
      EXPECT_EQ(le[i], p <= q);
      EXPECT_EQ(ge[i], p >= q);
      EXPECT_EQ(eq[i], p == q);
      EXPECT_EQ(ne[i], p != q);
    }
  }
}

TYPED_TEST(LanesFloat, FreeFunctionsEqualTheirFloatForms) {
  constexpr int W = TypeParam::value;
  using L = Lanes<W, float>;
  const std::vector<float> a = test_floats(3, 3000), b = test_floats(4, 3000),
                           c = test_floats(5, 3000);
  for (std::size_t at = 0; at < a.size(); at += W) {
    const L x = load<W>(a, at), y = load<W>(b, at + 3), z = load<W>(c, at + 11);
    const LaneMask<W, float> m = x < y;
    const L sel = select(m, x, z), mx = max_of(x, y), mn = min_of(x, y), cl = clamp_of(x, y, z),
            ab = abs_of(x), sq = sqrt_of(x), eigen_sqrt = sqrt(y), eigen_abs = abs(y);
    const LaneMask<W, float> fin = finite_of(x);
    for (int i = 0; i < W; ++i) {
      const float p = a[(at + i) % a.size()], q = y[i], r = z[i];
      SCOPED_TRACE(std::to_string(p) + ", " + std::to_string(q) + ", " + std::to_string(r));
      EXPECT_TRUE(same(lane(x, i), p));
      EXPECT_TRUE(same(sel[i], select(p < q, p, r)));
      EXPECT_TRUE(same(mx[i], max_of(p, q)));
      EXPECT_TRUE(same(mn[i], min_of(p, q)));
      EXPECT_TRUE(same(cl[i], clamp_of(p, q, r)));
      EXPECT_TRUE(same(ab[i], abs_of(p)));
      EXPECT_EQ(bits_of(ab[i]), bits_of(p) & 0x7fffffffu) << "abs clears the sign bit alone";
      EXPECT_TRUE(same(sq[i], sqrt_of(p)));
      EXPECT_TRUE(same(eigen_sqrt[i], std::sqrt(q)));
      EXPECT_TRUE(same(eigen_abs[i], std::abs(q)));
      EXPECT_EQ(fin[i], finite_of(p));
      EXPECT_EQ(lane(fin, i), std::isfinite(p));
    }
  }
  // The scalar forms are std's.
  EXPECT_TRUE(same(max_of(0.0f, -0.0f), std::max(0.0f, -0.0f)));
  EXPECT_TRUE(same(min_of(kNaN, 1.0f), std::min(kNaN, 1.0f)));
  EXPECT_TRUE(same(lane(2.5f, 0), 2.5f));
  EXPECT_TRUE(same(select(true, 1.0f, 2.0f), 1.0f));
  EXPECT_FALSE(finite_of(kInf));
  EXPECT_TRUE(std::isnan(sqrt_of(-1.0f)));
}

TYPED_TEST(LanesFloat, MasksCombineSelectAndCountAsBools) {
  constexpr int W = TypeParam::value;
  using L = Lanes<W, float>;
  using M = LaneMask<W, float>;
  static_assert(sizeof(M) == sizeof(L), "one 32-bit mask lane per float");
  static_assert(std::is_same_v<MaskOf<L>, M>);
  static_assert(std::is_same_v<MaskOf<float>, bool>);
  static_assert(std::is_same_v<CountOf<L>, LaneCount<W>>);
  const std::vector<float> a = test_floats(6, 600), b = test_floats(7, 600);
  LaneCount<W> count;
  std::vector<long> scalar_count(W, 0);
  for (std::size_t at = 0; at < a.size(); at += W) {
    const L x = load<W>(a, at), y = load<W>(b, at);
    const M p = x < y, q = x >= L(0.0f);
    M acc = M::none();
    acc |= p;
    const M r = select(q, p, ~p);
    count_if(count, p && q);
    bool any_and = false, all_or = true;
    for (int i = 0; i < W; ++i) {
      const bool sp = a[(at + i) % a.size()] < b[(at + i) % b.size()], sq = x[i] >= 0.0f;
      EXPECT_EQ(p[i], sp);
      EXPECT_EQ((p & q)[i], sp && sq);
      EXPECT_EQ((p | q)[i], sp || sq);
      EXPECT_EQ((p && q)[i], sp && sq);
      EXPECT_EQ((p || q)[i], sp || sq);
      EXPECT_EQ((!p)[i], !sp);
      EXPECT_EQ(lane_not(p)[i], !sp);
      EXPECT_EQ(acc[i], sp);
      EXPECT_EQ(r[i], select(sq, sp, !sp));
      EXPECT_EQ(lane(p, i), sp);
      scalar_count[static_cast<std::size_t>(i)] += (sp && sq) ? 1 : 0;
      any_and = any_and || (sp && sq);
      all_or = all_or && (sp || sq);
    }
    EXPECT_EQ(any(p & q), any_and);
    EXPECT_EQ(all(p | q), all_or);
  }
  for (int i = 0; i < W; ++i) EXPECT_EQ(lane(count, i), scalar_count[static_cast<std::size_t>(i)]);
  M m = M::none();
  EXPECT_FALSE(any(m));
  m.set(W - 1, true);
  EXPECT_TRUE(any(m) && !all(m) && m[W - 1] && !m[0]);
}

TYPED_TEST(LanesFloat, ABroadcastDoubleRoundsAsStaticCastToFloat) {
  constexpr int W = TypeParam::value;
  using L = Lanes<W, float>;
  // Ties to even (1 + 2^-24 rounds down, 1 + 3 * 2^-24 up), inexact constants, overflow to inf,
  // underflow to subnormals and to zero, signed zero, NaN.
  const std::vector<double> constants = {
      0.5, 0.1, -0.1, 1.0 + 0x1p-24, 1.0 + 3 * 0x1p-24, 1.0 + 0x1p-24 + 0x1p-50, 3.14159265358979,
      1e39, -1e39, 3.4028235677973366e38, 1e-40, 1e-46, -1e-46, 0.0, -0.0, 1.5e-45, 7e-46,
      std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
      0x1p-27, 0.78539816339744830962, 1.62858201153657823623e-02};
  for (double c : constants) {
    const L x(c);
    for (int i = 0; i < W; ++i) EXPECT_TRUE(same(x[i], static_cast<float>(c))) << c;
    EXPECT_TRUE(same(to_float(c), static_cast<float>(c))) << c;
  }
  const L f = 0.1f;  // a float broadcasts implicitly
  for (int i = 0; i < W; ++i) EXPECT_TRUE(same(f[i], 0.1f));
  const L zero = L(-0.0f) - L(0.0f);
  EXPECT_TRUE(std::signbit(zero[0])) << "-0 - 0 is -0, as for float";
}

TYPED_TEST(LanesFloat, ConversionsRoundAsTheScalarCasts) {
  constexpr int W = TypeParam::value;
  if constexpr (W <= 8) {  // double lanes come in widths 2, 4 and 8
    Rng rng(derive_seed(8, {0xc0}));
    std::vector<double> d = {0.0, -0.0, 1.0 + 0x1p-24, 1.0 + 3 * 0x1p-24, 1e39, -1e39, 1e-46,
                             -7e-46, 1.4e-45, 1e-310, std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::max(), 0.1, -2.0 / 3.0};
    for (int i = 0; i < 4000; ++i) {
      if (i % 2 == 0) {
        d.push_back(double_of_bits(rng.next_u64()));
      } else {
        // Near a float's midpoint: the float, plus half its ulp, plus or minus a few double ulps.
        const float f = static_cast<float>(std::exp2(-140.0 + 270.0 * rng.uniform()));
        const double half = 0.5 * (static_cast<double>(std::nextafter(f, kInf)) - f);
        d.push_back(static_cast<double>(f) + half + (static_cast<int>(rng.next_u64() % 5) - 2) *
                                                        std::ldexp(half, -28));
      }
    }
    const std::vector<float> f = test_floats(9, 4000);
    for (std::size_t at = 0; at < d.size(); at += W) {
      const Lanes<W> x = load<W>(d, at);
      const Lanes<W, float> y = to_float(x);
      const Lanes<W> back = to_double(y);
      const Lanes<W, float> g = load<W>(f, at);
      const Lanes<W> gd = to_double(g);
      for (int i = 0; i < W; ++i) {
        EXPECT_TRUE(same(y[i], static_cast<float>(x[i]))) << x[i];
        EXPECT_TRUE(same(back[i], static_cast<double>(y[i])));
        EXPECT_TRUE(same(gd[i], static_cast<double>(g[i])));
        EXPECT_TRUE(same(to_double(g[i]), static_cast<double>(g[i])));
      }
      const LaneMask<W> m = x < Lanes<W>(0.0);
      const LaneMask<W, float> mf = to_float(m);
      const LaneMask<W> md = to_double(mf);
      for (int i = 0; i < W; ++i) EXPECT_TRUE(mf[i] == m[i] && md[i] == m[i]);
    }
    static_assert(std::is_same_v<FloatOf<Lanes<W>>, Lanes<W, float>>);
    static_assert(std::is_same_v<DoubleOf<Lanes<W, float>>, Lanes<W>>);
  }
  static_assert(std::is_same_v<FloatOf<double>, float> && std::is_same_v<DoubleOf<float>, double>);
}

// What must not compile: a double (or double lanes) mixed with float lanes, whose meaning for
// T = float (arithmetic in double) lanes of floats cannot mirror.
template <class A, class B>
concept Multipliable = requires(A a, B b) { a * b; };
template <class A, class B>
concept Addable = requires(A a, B b) { a + b; };
template <class A, class B>
concept Comparable = requires(A a, B b) { a < b; };

TEST(LanesFloatTypes, DoubleOperandsDoNotMixWithFloatLanes) {
  using L = Lanes<8, float>;
  static_assert(!Multipliable<double, L> && !Multipliable<L, double>);
  static_assert(!Addable<double, L> && !Addable<L, double>);
  static_assert(!Comparable<L, double> && !Comparable<double, L>);
  static_assert(!Multipliable<Lanes<8>, L> && !Addable<L, Lanes<8>>);
  static_assert(!std::is_convertible_v<double, L>, "T(c) must be written out");
  static_assert(std::is_constructible_v<L, double>);
  static_assert(Multipliable<float, L> && Comparable<L, float> && std::is_convertible_v<float, L>);
  // The double lanes keep mixing with double, as before.
  static_assert(Multipliable<double, Lanes<8>> && std::is_convertible_v<double, Lanes<8>>);
  static_assert(std::is_same_v<decltype(Lanes<4>{}[0]), double>);
  static_assert(std::is_same_v<Eigen::NumTraits<L>::Literal, float>);
  static_assert(std::is_same_v<Eigen::NumTraits<Lanes<8>>::Literal, double>);
  static_assert(sizeof(Lanes<8, float>) == 32 && sizeof(Lanes<16, float>) == 64 &&
                sizeof(Lanes<2, float>) == 8);
}

TYPED_TEST(LanesFloat, AtanEqualsTheFloatKernelLaneByLane) {
  constexpr int W = TypeParam::value;
  const std::vector<float> a = test_floats(10, 20000);
  for (std::size_t at = 0; at < a.size(); at += W) {
    const Lanes<W, float> x = load<W>(a, at);
    const Lanes<W, float> r = atan_of(x), k = atan_kernel(x);
    for (int i = 0; i < W; ++i) {
      EXPECT_TRUE(same(r[i], atan_of(x[i]))) << x[i];
      EXPECT_TRUE(same(k[i], r[i]));
    }
  }
}

TYPED_TEST(LanesFloat, SinCosEqualsTheFloatFormLaneByLane) {
  constexpr int W = TypeParam::value;
  Rng rng(derive_seed(11, {0x5c}));
  std::vector<float> a = test_floats(12, 5000);
  for (int i = 0; i < 20000; ++i)  // mostly in the kernel's range, some beyond pi/4
    a.push_back(static_cast<float>((2.0 * rng.uniform() - 1.0) * (i % 7 == 0 ? 3.0 : 0.8) *
                                   std::pow(10.0, -8.0 * rng.uniform() * (i % 3 == 0))));
  for (std::size_t at = 0; at < a.size(); at += W) {
    const Lanes<W, float> x = load<W>(a, at), y = load<W>(a, at + 1);
    const SinCosOf<Lanes<W, float>> r = sin_cos(x);
    SinCosOf<Lanes<W, float>> r0, r1;
    sin_cos2(x, y, r0, r1);
    for (int i = 0; i < W; ++i) {
      const SinCosOf<float> one = sin_cos(x[i]);
      SinCosOf<float> p, q;
      sin_cos2(x[i], y[i], p, q);
      EXPECT_TRUE(same(r.s[i], one.s)) << x[i];
      EXPECT_TRUE(same(r.c[i], one.c)) << x[i];
      EXPECT_TRUE(same(r0.s[i], p.s) && same(r0.c[i], p.c) && same(r1.s[i], q.s) &&
                  same(r1.c[i], q.c));
    }
  }
}

// Accuracy of the float forms. The reference is the double function rounded to float (within
// half an ulp of the exact value, but for the rare argument whose double result sits within a
// double ulp of a float midpoint); the C library's float functions are reported beside it.
TEST(LanesFloatAccuracy, AtanIsWithinOneUlpOfTheCorrectlyRoundedValue) {
  // Each of fdlibm's five intervals on its own: log-uniform below 7/16 (down to 2^-30) and
  // above 39/16 (up to 2^70), uniform in the three between; both signs.
  struct Interval {
    double from, to;
    bool log;
    double max_fraction;  // of arguments one ulp off, a little above what this machine shows
  };
  const Interval intervals[] = {{0x1p-30, 0.4375, true, 0.01},  {0.4375, 0.6875, false, 0.07},
                                {0.6875, 1.1875, false, 0.08}, {1.1875, 2.4375, false, 0.06},
                                {2.4375, 0x1p70, true, 0.02}};
  Rng rng(derive_seed(13, {0xa7}));
  const int n = 100000;
  for (const Interval& in : intervals) {
    std::int64_t worst = 0;
    long differ = 0, differ_lib = 0;
    for (int i = 0; i < n; ++i) {
      const double u = rng.uniform();
      const double m = in.log ? in.from * std::pow(in.to / in.from, u) : in.from + (in.to - in.from) * u;
      const float x = static_cast<float>(i % 2 ? -m : m);
      const float k = atan_of(x);
      const float ref = static_cast<float>(std::atan(static_cast<double>(x)));
      worst = std::max(worst, ulps_apart(k, ref));
      differ += k != ref;
      differ_lib += k != std::atan(x);
    }
    SCOPED_TRACE("|x| in [" + std::to_string(in.from) + ", " + std::to_string(in.to) + ")");
    EXPECT_LE(worst, 1);
    EXPECT_LT(differ, in.max_fraction * n) << "last-bit differences from the correct rounding";
    std::printf("atan float, |x| in [%g, %g): %.2f %% of arguments 1 ulp from the correctly "
                "rounded value (max %lld ulp); %.2f %% differ from atanf\n",
                in.from, in.to, 100.0 * differ / n, static_cast<long long>(worst),
                100.0 * differ_lib / n);
  }
  EXPECT_EQ(atan_of(0.0f), 0.0f);
  EXPECT_TRUE(std::signbit(atan_of(-0.0f)));
  EXPECT_EQ(atan_of(kInf), static_cast<float>(std::atan(INFINITY)));
  EXPECT_EQ(atan_of(-kInf), -static_cast<float>(std::atan(INFINITY)));
  EXPECT_TRUE(std::isnan(atan_of(kNaN)));
  EXPECT_EQ(atan_of(1e-40f), 1e-40f) << "a subnormal is its own atan";
}

TEST(LanesFloatAccuracy, SinAndCosAreWithinOneUlpOfTheCorrectlyRoundedValueOnTheQuarterPeriod) {
  Rng rng(derive_seed(14, {0x5f}));
  std::int64_t worst_s = 0, worst_c = 0, worst_lib = 0;
  long differ = 0, differ_lib = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    // Angles of every scale the simulation sees, from 1e-12 rad to pi/4.
    const double scale = std::pow(10.0, -12.0 * rng.uniform());
    const float x = static_cast<float>((2.0 * rng.uniform() - 1.0) * 0.7853981633974483 * scale);
    const SinCosOf<float> sc = sin_cos(x);
    const float s = static_cast<float>(std::sin(static_cast<double>(x)));
    const float c = static_cast<float>(std::cos(static_cast<double>(x)));
    worst_s = std::max(worst_s, ulps_apart(sc.s, s));
    worst_c = std::max(worst_c, ulps_apart(sc.c, c));
    worst_lib = std::max({worst_lib, ulps_apart(sc.s, std::sin(x)), ulps_apart(sc.c, std::cos(x))});
    differ += (sc.s != s) + (sc.c != c);
    differ_lib += (sc.s != std::sin(x)) + (sc.c != std::cos(x));
  }
  EXPECT_LE(worst_s, 1);
  EXPECT_LE(worst_c, 1);
  EXPECT_LT(differ, 2 * n / 50) << "last-bit differences from the correctly rounded sin and cos";
  std::printf("sin/cos float: %.3f %% of results 1 ulp from the correctly rounded value (max %lld "
              "/ %lld ulp); %.3f %% differ from sinf/cosf (max %lld ulp)\n",
              100.0 * differ / (2 * n), static_cast<long long>(worst_s),
              static_cast<long long>(worst_c), 100.0 * differ_lib / (2 * n),
              static_cast<long long>(worst_lib));
  // Outside the quarter period the C library's float functions are used.
  for (float x : {0.7853982f, -1.0f, 3.0f, 1e6f}) {
    EXPECT_EQ(sin_cos(x).s, std::sin(x)) << x;
    EXPECT_EQ(sin_cos(x).c, std::cos(x)) << x;
  }
  EXPECT_TRUE(std::signbit(sin_cos(-0.0f).s));
  EXPECT_EQ(sin_cos(-0.0f).c, 1.0f);
  EXPECT_TRUE(std::isnan(sin_cos(kNaN).s) && std::isnan(sin_cos(kInf).c));
}

// --- Generic code written once over T ----------------------------------------------------

template <class T>
struct PidOf {
  T integral = T(0.0);
  T previous = T(0.0);
};

/// A PID step with anti-windup, in T's arithmetic: every constant is T(c).
template <class T>
T pid_step(PidOf<T>& s, T error, T kp, T ki, T kd, T dt) {
  s.integral = clamp_of(s.integral + error * dt, T(-0.3), T(0.3));
  const T derivative = (error - s.previous) / dt;
  s.previous = error;
  const T u = kp * error + ki * s.integral + kd * derivative;
  return select(finite_of(u), clamp_of(u, T(-12.5), T(12.5)), T(0.0));
}

/// An attitude-like update over Eigen vectors of T: the fixed-order reductions, atan, sin_cos,
/// and an Eigen double factor (rounded to float by Eigen for float and for float lanes alike).
template <class T>
Vec3Of<T> attitude_step(const Vec3Of<T>& e, const Vec3Of<T>& w, T k) {
  const SinCosOf<T> sc = sin_cos(e[0]);
  Vec3Of<T> r = cross3(e, w) * k + 0.1 * e - Vec3Of<T>::Constant(T(0.01));
  r[2] = atan_of(r[2] * T(3.0)) + sc.s * sc.c - sqrt_of(abs_of(dot3(e, w)));
  r[1] = r[1] / (T(1.0) + norm3(r)) + max_of(sum3(e), T(-0.5));
  return r;
}

/// A float controller on a double plant: the plant integrates in D (double or Lanes<W>), the
/// controller computes in FloatOf<D>, the conversions sit between them.
template <class D>
D closed_loop(D setpoint, FloatOf<D> kp, int steps) {
  using F = FloatOf<D>;
  PidOf<F> pid;
  Vec3Of<F> e = Vec3Of<F>::Zero(), w = Vec3Of<F>::Constant(F(0.2f));
  D x(0.0), v(0.0);
  const D dt(0.01);
  for (int i = 0; i < steps; ++i) {
    const F u = pid_step(pid, to_float(setpoint - x), kp, F(0.8), F(0.05), to_float(dt));
    e[0] = to_float(x);
    e[1] = u * F(0.01);
    e = attitude_step(e, w, F(0.5));
    v = v + dt * (to_double(u + F(0.001) * e[2]) - D(0.7) * v);
    x = x + dt * v;
  }
  return x;
}

TYPED_TEST(LanesFloat, GenericCodeGivesEachLaneItsFloatBits) {
  constexpr int W = TypeParam::value;
  using L = Lanes<W, float>;
  Rng rng(derive_seed(15, {0x91}));
  L kp, ki, kd, dt;
  Vec3Of<L> e, w;
  for (int i = 0; i < W; ++i) {
    kp.set(i, static_cast<float>(0.5 + 4.0 * rng.uniform()));
    ki.set(i, static_cast<float>(2.0 * rng.uniform()));
    kd.set(i, i == 1 ? kInf : static_cast<float>(0.1 * rng.uniform()));  // lane 1's u is NaN
    dt.set(i, static_cast<float>(0.001 + 0.01 * rng.uniform()));
    for (int k = 0; k < 3; ++k) {
      e[k].set(i, static_cast<float>(2.0 * rng.uniform() - 1.0));
      w[k].set(i, static_cast<float>(4.0 * rng.uniform() - 2.0));
    }
  }
  PidOf<L> pid;
  std::vector<PidOf<float>> pid1(W);
  for (int step = 0; step < 300; ++step) {
    L err;
    for (int i = 0; i < W; ++i) err.set(i, static_cast<float>(std::sin(0.05 * step + i)));
    const L u = pid_step(pid, err, kp, ki, kd, dt);
    const Vec3Of<L> next = attitude_step(e, w, u);
    for (int i = 0; i < W; ++i) {
      const float u1 = pid_step(pid1[static_cast<std::size_t>(i)], err[i], kp[i], ki[i], kd[i],
                                dt[i]);
      ASSERT_TRUE(same(u[i], u1)) << "step " << step << ", lane " << i;
      Vec3Of<float> e1, w1;
      for (int k = 0; k < 3; ++k) {
        e1[k] = e[k][i];
        w1[k] = w[k][i];
      }
      const Vec3Of<float> next1 = attitude_step(e1, w1, u1);
      for (int k = 0; k < 3; ++k) ASSERT_TRUE(same(next[k][i], next1[k])) << "step " << step;
    }
    e = next;
  }
  if constexpr (W <= 8) {
    Lanes<W> setpoint;
    L gain;
    for (int i = 0; i < W; ++i) {
      setpoint.set(i, 0.3 * (i + 1));
      gain.set(i, static_cast<float>(1.0 + 0.5 * i));
    }
    const Lanes<W> x = closed_loop(setpoint, gain, 400);
    for (int i = 0; i < W; ++i) EXPECT_TRUE(same(x[i], closed_loop(setpoint[i], gain[i], 400)));
  }
}

}  // namespace
}  // namespace quadtune
