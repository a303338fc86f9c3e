// NormalStreamOf (core/normal_stream.hpp): the generator against the reference algorithm's
// outputs, the uniforms equal to Rng's, every lane of every width equal to the scalar stream
// bit for bit, the accuracy of its own log, sin and cos, and the statistics of its normals.
// Only the instruction set this file is compiled for is exercised here; the lane kernels
// compile the same inline code for theirs.
#include "core/normal_stream.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

// Known answers of xoshiro256** (Blackman and Vigna's xoshiro256starstar.c) and of its seeding
// through splitmix64, from a short Python reimplementation of the published C code
// (arbitrary-precision integers masked to 64 bits), run once and pasted here. The first vector
// is the one the reference's authors' state {1, 2, 3, 4} gives (11520, 0, 1509978240, ...).
const Rng::State kState1234 = {1, 2, 3, 4};
const std::uint64_t kOutputs1234[8] = {
    0x0000000000002d00ull, 0x0000000000000000ull, 0x000000005a007080ull, 0x10e0000000009d80ull,
    0x10e0b61ce1009d80ull, 0x0870021ce143ad00ull, 0xe071c3c2e143f089ull, 0x75a1690ef7a20380ull};

struct SeededAnswer {
  std::uint64_t seed;
  Rng::State state;
  std::uint64_t outputs[8];
};
const SeededAnswer kSeeded[] = {
    {0,
     {0xe220a8397b1dcdafull, 0x6e789e6aa1b965f4ull, 0x06c45d188009454full, 0xf88bb8a8724c81ecull},
     {0x99ec5f36cb75f2b4ull, 0xbf6e1f784956452aull, 0x1a5f849d4933e6e0ull, 0x6aa594f1262d2d2cull,
      0xbba5ad4a1f842e59ull, 0xffef8375d9ebcacaull, 0x6c160deed2f54c98ull, 0x8920ad648fc30a3full}},
    {42,
     {0xbdd732262feb6e95ull, 0x28efe333b266f103ull, 0x47526757130f9f52ull, 0x581ce1ff0e4ae394ull},
     {0x15780b2e0c2ec716ull, 0x6104d9866d113a7eull, 0xae17533239e499a1ull, 0xecb8ad4703b360a1ull,
      0xfde6dc7fe2ec5e64ull, 0xc50da53101795238ull, 0xb82154855a65ddb2ull, 0xd99a2743ebe60087ull}},
    {0xDEADBEEFCAFEF00Dull,
     {0x901d4f652fb472cbull, 0xa7ce246440f74527ull, 0x19b40bbbb9380d34ull, 0xe7a86dc5be618392ull},
     {0x9e32cfb5bb93eebbull, 0x16006bd9d4ac0014ull, 0x8ada5d6d34b6538eull, 0x7c327ca32346a238ull,
      0xc43a6d6a3492ced2ull, 0xdb639ecb036a9c04ull, 0xc5a4b301c52fcfa4ull, 0xbcc5e0efaa8ded95ull}},
};

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// |a - b| in units in the last place of the long double reference b rounded to double.
double ulp_error(double a, long double b) {
  if (static_cast<long double>(a) == b) return 0.0;
  const double mag = std::abs(static_cast<double>(b));
  const double ulp = std::nextafter(mag, INFINITY) - mag;
  return static_cast<double>(std::abs(static_cast<long double>(a) - b) / ulp);
}

TEST(NormalStream, XoshiroMatchesTheReferenceOutputs) {
  Rng rng;
  rng.set_state(kState1234);
  NormalStreamOf<double> one;
  one.set_lane_state(0, kState1234);
  NormalStreamOf<Lanes<4>> four;
  for (int i = 0; i < 4; ++i) four.set_lane_state(i, kState1234);
  for (std::uint64_t want : kOutputs1234) {
    EXPECT_EQ(rng.next_u64(), want);
    EXPECT_EQ(one.next_u64(), want);
    const auto got = four.next_u64();
    for (int i = 0; i < 4; ++i) EXPECT_EQ(got[i], want) << "lane " << i;
  }
}

TEST(NormalStream, SeedingIsRngsSplitmix64) {
  NormalStreamOf<Lanes<4>> lanes;  // lane i seeded from kSeeded[i % 3]
  for (int i = 0; i < 4; ++i) lanes.seed_lane(i, kSeeded[i % 3].seed);
  for (const SeededAnswer& a : kSeeded) {
    Rng rng(a.seed);
    EXPECT_EQ(rng.state(), a.state);
    NormalStreamOf<double> one(a.seed);
    EXPECT_EQ(one.lane_state(0), a.state);
    for (std::uint64_t want : a.outputs) {
      EXPECT_EQ(rng.next_u64(), want);
      EXPECT_EQ(one.next_u64(), want);
    }
  }
  for (int k = 0; k < 8; ++k) {
    const auto got = lanes.next_u64();
    for (int i = 0; i < 4; ++i) EXPECT_EQ(got[i], kSeeded[i % 3].outputs[k]) << "lane " << i;
  }
}

TEST(NormalStream, UniformsEqualRngsCallForCall) {
  for (std::uint64_t seed : {0ull, 1ull, 42ull, 0xFFFFFFFFFFFFFFFFull}) {
    Rng rng(seed);
    NormalStreamOf<double> one(seed);
    NormalStreamOf<Lanes<2>> two(seed);
    long mismatches = 0;
    for (int k = 0; k < 20000; ++k) {
      const bool open0 = k % 3 == 1;
      const double want = open0 ? rng.uniform_open0() : rng.uniform();
      const double got = open0 ? one.uniform_open0() : one.uniform();
      const Lanes<2> got2 = open0 ? two.uniform_open0() : two.uniform();
      mismatches += bits(got) != bits(want);
      mismatches += bits(got2[0]) != bits(want) || bits(got2[1]) != bits(want);
    }
    EXPECT_EQ(mismatches, 0) << "seed " << seed;
  }
  // The smallest draws, exactly: output 0 gives 0 and 2^-53, 0x2d00 gives 5 2^-53.
  NormalStreamOf<Lanes<2>> edge;
  edge.set_lane_state(0, {0, 0, 0, 0});  // all zero: xoshiro's fixed point, output 0 forever
  edge.set_lane_state(1, kState1234);
  const Lanes<2> u = edge.uniform(), v = edge.uniform_open0();
  EXPECT_EQ(u[0], 0.0);
  EXPECT_EQ(v[0], 0x1p-53);
  EXPECT_EQ(u[1], static_cast<double>(kOutputs1234[0] >> 11) * 0x1p-53);
  EXPECT_EQ(v[1], 0x1p-53);  // the reference's second output is 0
}

// Every draw of lane i of width W equals the scalar stream seeded as lane i, bit for bit.
template <int W>
void expect_lanes_equal_scalar_streams() {
  const std::uint64_t seeds[8] = {7,   0, 0xFFFFFFFFFFFFFFFFull, derive_seed(5, {1}),
                                  123, 1, derive_seed(5, {2}),   0x8000000000000000ull};
  NormalStreamOf<Lanes<W>> lanes;
  NormalStreamOf<double> scalar[W];
  for (int i = 0; i < W; ++i) {
    lanes.seed_lane(i, seeds[i]);
    scalar[i].seed_lane(0, seeds[i]);
  }
  long mismatches = 0;
  for (int k = 0; k < 5000; ++k) {
    // Mixed calls, so the lanes stay in step through every kind of draw.
    if (k % 7 == 3) {
      const Lanes<W> u = lanes.uniform();
      for (int i = 0; i < W; ++i) mismatches += bits(u[i]) != bits(scalar[i].uniform());
    }
    if (k % 11 == 5) {
      const Lanes<W> u = lanes.uniform_open0();
      for (int i = 0; i < W; ++i) mismatches += bits(u[i]) != bits(scalar[i].uniform_open0());
    }
    Lanes<W> a, b;
    lanes.normal_pair(a, b);
    for (int i = 0; i < W; ++i) {
      double sa = 0.0, sb = 0.0;
      scalar[i].normal_pair(sa, sb);
      mismatches += bits(a[i]) != bits(sa) || bits(b[i]) != bits(sb);
    }
  }
  EXPECT_EQ(mismatches, 0) << "W = " << W;
}

TEST(NormalStream, EveryLaneEqualsTheScalarStreamBitForBit) {
  expect_lanes_equal_scalar_streams<2>();
  expect_lanes_equal_scalar_streams<4>();
  expect_lanes_equal_scalar_streams<8>();
}

TEST(NormalStream, NormalPairIsBoxMullerOfRngsUniforms) {
  // Rng::normal takes the same two uniforms and returns r cos(2 pi u2) through the C library:
  // the pair's first normal is that number, up to the last bits.
  Rng rng(9);
  NormalStreamOf<double> one(9);
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    double a = 0.0, b = 0.0;
    one.normal_pair(a, b);
    worst = std::max(worst, std::abs(a - rng.normal()));
  }
  EXPECT_LT(worst, 1e-13);
}

TEST(NormalStream, LogIsWithinOneUlp) {
  // Every scale of (0, 1]: u1 as the draws make it (multiples of 2^-53), doubles of random
  // exponent and mantissa, and the neighbourhood of 1, where log x ~ x - 1 is small.
  Rng rng(derive_seed(17, {0x10}));
  std::vector<double> xs;
  for (int k = 0; k < 1000000; ++k) xs.push_back(rng.uniform_open0());
  for (int k = 0; k < 1000000; ++k)
    xs.push_back(std::ldexp(1.0 + rng.uniform(), -1 - static_cast<int>(rng.below(1022))));
  for (int j = 1; j <= 100000; ++j) xs.push_back(1.0 - j * 0x1p-53);
  for (double x : {1.0, 0x1p-53, 0x1p-1022, 0.5, 0.7071067811865476, 0.7071067811865475})
    xs.push_back(x);
  double worst_true = 0.0;
  std::uint64_t worst_lib = 0;
  for (double x : xs) {
    const double got = normal_stream_detail::log_kernel(x);
    worst_true = std::max(worst_true, ulp_error(got, std::log(static_cast<long double>(x))));
    const std::uint64_t a = bits(got), b = bits(std::log(x));
    worst_lib = std::max(worst_lib, a > b ? a - b : b - a);
  }
  EXPECT_LT(worst_true, 1.0);  // against the long double log: fdlibm's bound
  EXPECT_LE(worst_lib, 1u);    // against the C library's double log
  EXPECT_EQ(bits(normal_stream_detail::log_kernel(1.0)), bits(0.0));
  EXPECT_EQ(normal_stream_detail::log_kernel(0.5), -0.6931471805599453);
}

TEST(NormalStream, SinCosOfTurnsAreWithinTwoUlp) {
  // The reference reduces u by its own nearest quarter and rotates the long double sin and cos
  // of the remainder (std::sin(2 pi u) loses its relative accuracy near the zeros).
  Rng rng(derive_seed(17, {0x11}));
  std::vector<double> us;
  for (int k = 0; k < 1000000; ++k) us.push_back(rng.uniform());
  for (int q = 0; q < 8; ++q)  // both sides of every eighth of a turn
    for (int j = -20; j <= 20; ++j)
      if (q > 0 || j >= 0) us.push_back(q * 0.125 + j * 0x1p-53);
  const long double two_pi = 6.283185307179586476925286766559L;
  double worst_s = 0.0, worst_c = 0.0;
  for (double u : us) {
    double s = 0.0, c = 0.0;
    normal_stream_detail::sin_cos_turns(u, s, c);
    const double q = std::nearbyint(4.0 * u);
    const long double t = two_pi * (static_cast<long double>(u) - static_cast<long double>(q) / 4);
    const long double st = std::sin(t), ct = std::cos(t);
    const int quadrant = static_cast<int>(q) % 4;
    const long double want_s = quadrant == 0 ? st : quadrant == 1 ? ct : quadrant == 2 ? -st : -ct;
    const long double want_c = quadrant == 0 ? ct : quadrant == 1 ? -st : quadrant == 2 ? -ct : st;
    worst_s = std::max(worst_s, ulp_error(s, want_s));
    worst_c = std::max(worst_c, ulp_error(c, want_c));
  }
  EXPECT_LT(worst_s, 2.0);
  EXPECT_LT(worst_c, 2.0);
  double s = 0.0, c = 0.0;
  normal_stream_detail::sin_cos_turns(0.0, s, c);
  EXPECT_EQ(bits(s), bits(0.0));
  EXPECT_EQ(c, 1.0);
  normal_stream_detail::sin_cos_turns(0.25, s, c);
  EXPECT_EQ(s, 1.0);
  EXPECT_EQ(c, 0.0);
  normal_stream_detail::sin_cos_turns(0.5, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, -1.0);
}

// A million normals (half a million pairs, eight lanes) against N(0, 1). Standard errors at
// n = 1e6: mean 0.001, variance 0.0014, skewness 0.0024, kurtosis 0.0049 (sqrt(24 / n)),
// P(|x| < 1) 0.00047, P(|x| > 3) 0.000052, corr(a, b) 0.0014 (over the pairs); each tolerance
// is about five of them. A wrong transform fails them: sqrt(-log u1) (no 2) halves the
// variance, 2 pi -> pi gives cos a mean of 2/pi r, a log off by a constant factor scales the
// variance, sin and cos of different angles correlate a with b.
TEST(NormalStream, NormalsHaveTheNormalDistributionsMoments) {
  NormalStreamOf<Lanes<8>> lanes;
  for (int i = 0; i < 8; ++i) lanes.seed_lane(i, derive_seed(2024, {static_cast<std::uint64_t>(i)}));
  const int pairs = 62500;  // x 8 lanes x 2 = 1e6
  double m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0, ab = 0.0;
  long within1 = 0, beyond3 = 0;
  for (int k = 0; k < pairs; ++k) {
    Lanes<8> a, b;
    lanes.normal_pair(a, b);
    for (int i = 0; i < 8; ++i) {
      ab += a[i] * b[i];
      for (double x : {a[i], b[i]}) {
        const double x2 = x * x;
        m1 += x;
        m2 += x2;
        m3 += x2 * x;
        m4 += x2 * x2;
        within1 += std::abs(x) < 1.0;
        beyond3 += std::abs(x) > 3.0;
      }
    }
  }
  const double n = 2.0 * 8.0 * pairs;
  m1 /= n;
  m2 /= n;
  m3 /= n;
  m4 /= n;
  const double var = m2 - m1 * m1;
  EXPECT_NEAR(m1, 0.0, 0.005);
  EXPECT_NEAR(var, 1.0, 0.007);
  EXPECT_NEAR(m3 / std::pow(var, 1.5), 0.0, 0.012);
  EXPECT_NEAR(m4 / (var * var), 3.0, 0.025);
  EXPECT_NEAR(within1 / n, 0.6826894921370859, 0.0024);
  EXPECT_NEAR(beyond3 / n, 0.0026997960632601866, 0.00026);
  EXPECT_NEAR(ab / (n / 2.0), 0.0, 0.007);
}

}  // namespace
}  // namespace quadtune
