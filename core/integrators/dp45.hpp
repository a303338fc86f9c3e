#pragma once
// Adaptive Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving
// ODEs I, §II.4–5), for verification runs. Fifth-order solution propagated (local
// extrapolation), fourth-order embedded solution for the error estimate, FSAL.
//
//   c  | a
//   0    |
//   1/5  | 1/5
//   3/10 | 3/40        9/40
//   4/5  | 44/45      -56/15       32/9
//   8/9  | 19372/6561 -25360/2187  64448/6561  -212/729
//   1    | 9017/3168  -355/33      46732/5247   49/176   -5103/18656
//   1    | 35/384      0           500/1113     125/192  -2187/6784     11/84
//   -----+---------------------------------------------------------------------------
//   b    | 35/384      0           500/1113     125/192  -2187/6784     11/84     0
//   b*   | 5179/57600  0           7571/16695   393/640  -92097/339200  187/2100  1/40
//
// x_new = x + h sum b_i k_i; k7 = f(t + h, x_new) is the next step's k1 (FSAL).
// Error estimate e = h sum (b_i - b*_i) k_i, measured in the mixed RMS norm
//   err = sqrt( (1/N) sum_j ( e_j / (atol + rtol max(|x_j|, |x_new_j|)) )^2 ),
// a step is accepted when err <= 1, and the next step is
//   h_next = h min(5, max(0.2, 0.9 err^(-1/5)))   (no growth right after a rejection).
// A non-finite err (f returned NaN/inf) counts as a rejection with the factor 0.2.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "core/format.hpp"
#include "core/integrators/integrator.hpp"

namespace quadtune {

struct Dp45Options {
  double rtol = 1e-8;           ///< relative tolerance [-]
  double atol = 1e-10;          ///< absolute tolerance [state units]
  double h_initial = 1e-3;      ///< first step when the carried h is not positive [s]
  double h_min = 1e-10;         ///< a step rejected below this fails the advance [s]
  double h_max = 0.1;           ///< largest step [s]
  long max_steps = 10'000'000;  ///< accepted + rejected steps per dp45_advance call

  [[nodiscard]] std::optional<std::string> validate() const {
    auto fail = [](const char* name, double value, const char* want) {
      std::ostringstream os;
      os << "dp45." << name << " = " << format_number(value) << ": " << want;
      return std::optional<std::string>(os.str());
    };
    if (!(std::isfinite(rtol) && rtol >= 0.0)) return fail("rtol", rtol, "must be finite and >= 0");
    if (!(std::isfinite(atol) && atol >= 0.0)) return fail("atol", atol, "must be finite and >= 0");
    if (rtol == 0.0 && atol == 0.0)
      return fail("atol", atol, "must be > 0 when dp45.rtol = 0 (no tolerance at all)");
    if (!(std::isfinite(h_min) && h_min > 0.0)) return fail("h_min", h_min, "must be finite and > 0");
    if (!(std::isfinite(h_max) && h_max >= h_min))
      return fail("h_max", h_max, "must be finite and >= dp45.h_min");
    if (!(std::isfinite(h_initial) && h_initial > 0.0))
      return fail("h_initial", h_initial, "must be finite and > 0");
    if (max_steps < 1) return fail("max_steps", static_cast<double>(max_steps), "must be at least 1");
    return std::nullopt;
  }
};

struct Dp45Stats {
  long accepted = 0;
  long rejected = 0;
  long evaluations = 0;  ///< calls of f
};

/// Advances x from t0 to exactly t1 (>= t0), the last step shortened to land on t1. `h` is
/// the step-size proposal carried between calls (<= 0 or non-finite: start at h_initial).
/// Returns false, with x and h at the last accepted point, when a rejected step would fall
/// below h_min, when max_steps is exceeded, or when t1 < t0.
/// A step shortened only to land on t1 does not shrink the carried h.
template <int N, class F>
bool dp45_advance(const F& f, double t0, double t1, StateVec<N>& x, double& h,
                  const Dp45Options& o, Dp45Stats& stats) {
  static_assert(N != Eigen::Dynamic, "dp45_advance needs a fixed-size state");
  if (!(t1 >= t0)) return false;
  if (!(std::isfinite(h) && h > 0.0)) h = o.h_initial;
  h = std::clamp(h, o.h_min, o.h_max);
  if (t1 == t0) return true;

  constexpr double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
  constexpr double a21 = 1.0 / 5.0;
  constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
  constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
  constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                   a54 = -212.0 / 729.0;
  constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                   a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
  constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                   b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
  constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                   e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
  constexpr double safety = 0.9, min_factor = 0.2, max_factor = 5.0;

  double t = t0;
  StateVec<N> k1 = f(t, x);
  ++stats.evaluations;
  long steps = 0;
  bool rejected_last = false;
  while (t < t1) {
    if (++steps > o.max_steps) return false;
    const bool last = t + h >= t1;
    const double h_try = last ? t1 - t : h;
    // Stages 6 and 7 sit at t + h_try; on the last step that is t1 itself, not t + (t1 - t).
    const double t_end = last ? t1 : t + h_try;

    const StateVec<N> x2 = x + h_try * (a21 * k1);
    const StateVec<N> k2 = f(t + c2 * h_try, x2);
    const StateVec<N> x3 = x + h_try * (a31 * k1 + a32 * k2);
    const StateVec<N> k3 = f(t + c3 * h_try, x3);
    const StateVec<N> x4 = x + h_try * (a41 * k1 + a42 * k2 + a43 * k3);
    const StateVec<N> k4 = f(t + c4 * h_try, x4);
    const StateVec<N> x5 = x + h_try * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
    const StateVec<N> k5 = f(t + c5 * h_try, x5);
    const StateVec<N> x6 = x + h_try * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
    const StateVec<N> k6 = f(t_end, x6);
    const StateVec<N> x_new = x + h_try * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    const StateVec<N> k7 = f(t_end, x_new);
    stats.evaluations += 6;

    const StateVec<N> err_vec = h_try * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    const StateVec<N> scale =
        (o.atol + o.rtol * x.cwiseAbs().cwiseMax(x_new.cwiseAbs()).array()).matrix();
    double err = std::sqrt(err_vec.cwiseQuotient(scale).squaredNorm() / static_cast<double>(N));
    if (!std::isfinite(err)) err = HUGE_VAL;

    // Unclamped growth; err == 0 (e.g. a polynomial the pair integrates exactly) grows most.
    const double grow = err > 0.0 ? safety * std::pow(err, -0.2) : HUGE_VAL;

    if (err <= 1.0) {
      ++stats.accepted;
      t = t_end;
      x = x_new;
      k1 = k7;
      // A step cut short to land on t1 says nothing against the longer step h: the
      // estimate may grow up to max_factor times h instead of h_try.
      const double h_ref = last ? h : h_try;
      double h_next = std::clamp(h_try * grow, min_factor * h_try, max_factor * h_ref);
      if (rejected_last) h_next = std::min(h_next, h_ref);
      h = std::min(h_next, o.h_max);
      rejected_last = false;
    } else {
      ++stats.rejected;
      h = h_try * std::clamp(grow, min_factor, 1.0);
      rejected_last = true;
      if (h < o.h_min) return false;
    }
  }
  return true;
}

}  // namespace quadtune
