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

namespace quadtune {

struct SinCos {
  double s;  ///< sin x
  double c;  ///< cos x
};

inline SinCos sin_cos(double x) {
  constexpr double kQuarterPi = 0.78539816339744830962;
  const double ax = std::abs(x);
  if (!(ax <= kQuarterPi)) return {std::sin(x), std::cos(x)};
  if (ax < 0x1p-27) return {x, 1.0};  // correctly rounded there; keeps sin(-0) = -0
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x, w = z * z;
  // Split Horner chains: shorter dependency chains, the same polynomials.
  const double rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const double rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z, one_minus_hz = 1.0 - hz;
  return {x + z * x * (S1 + z * rs), one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * rc)};
}

}  // namespace quadtune
