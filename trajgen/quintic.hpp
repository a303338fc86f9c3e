#pragma once
// Minimum-jerk quintic on local time [0, T] (docs/trajectories.md).
//
// With tau = t / T, h = q1 - q0 and the end rates scaled to tau
// (V0 = v0 T, A0 = a0 T^2, V1 = v1 T, A1 = a1 T^2):
//
//   q(tau) = b0 + b1 tau + b2 tau^2 + b3 tau^3 + b4 tau^4 + b5 tau^5
//   b0 = q0,  b1 = V0,  b2 = A0 / 2
//   b3 =  10 h - 6 V0 - 4 V1 - (3 A0 -   A1) / 2
//   b4 = -15 h + 8 V0 + 7 V1 + (3 A0 - 2 A1) / 2
//   b5 =   6 h - 3 V0 - 3 V1 - (  A0 -   A1) / 2
//
// the closed-form solution of the 6x6 system q, q', q'' given at tau = 0 and 1. With zero end
// rates it is q0 + h (10 tau^3 - 15 tau^4 + 6 tau^5). Coefficients are kept in normalised time
// so that long segments (T = 25 s gives T^5 ~ 1e7) do not lose digits, and the polynomial is
// also kept expanded about its end (u = 1 - tau, the move run backwards: same formulas with
// the ends swapped and velocities negated); each half of [0, T] uses the expansion about its
// own end, so both end conditions hold to rounding of the inputs.
//
// On the closed interval [0, T] the polynomial is evaluated, so t = T gives the end velocity
// and acceleration. Outside it the segment holds the nearer end position with zero
// derivatives: a caller that wants continuation evaluates the next segment instead, and a
// reference sampled past its end must not keep extrapolating a fifth-degree polynomial.
#include <array>

namespace quadtune {

/// One axis of a reference sample: position and its first three derivatives.
struct AxisSample {
  double q = 0.0;  ///< position [m or rad]
  double v = 0.0;  ///< velocity [unit/s]
  double a = 0.0;  ///< acceleration [unit/s^2]
  double j = 0.0;  ///< jerk [unit/s^3]
};

/// Boundary state at one end of a segment.
struct AxisState {
  double q = 0.0;  ///< position [m or rad]
  double v = 0.0;  ///< velocity [unit/s]
  double a = 0.0;  ///< acceleration [unit/s^2]
};

class QuinticSegment {
 public:
  /// A zero segment of unit length (q = 0 everywhere); lets segments live in arrays.
  QuinticSegment() = default;

  /// Throws std::invalid_argument unless T > 0 and every value is finite.
  QuinticSegment(double T, const AxisState& start, const AxisState& end);

  /// Rest-to-rest move from q0 to q1 (zero velocity and acceleration at both ends).
  static QuinticSegment rest_to_rest(double T, double q0, double q1) {
    return QuinticSegment(T, AxisState{q0, 0.0, 0.0}, AxisState{q1, 0.0, 0.0});
  }

  /// Position and derivatives at local time t; clamped outside [0, T] (see the header).
  [[nodiscard]] AxisSample eval(double t) const noexcept;

  [[nodiscard]] double duration() const noexcept { return T_; }

  /// Coefficients c0..c5 of q(t) = sum c_k t^k in local (unnormalised) time.
  [[nodiscard]] std::array<double, 6> coefficients() const noexcept;

  /// What eval() works from: the coefficients in tau = t / T and in u = 1 - tau, and 1 / T.
  /// For evaluators that take several axes at once (trajgen/quintic_block.hpp).
  [[nodiscard]] const std::array<double, 6>& tau_coefficients() const noexcept { return b_; }
  [[nodiscard]] const std::array<double, 6>& u_coefficients() const noexcept { return e_; }
  [[nodiscard]] double inv_duration() const noexcept { return inv_T_; }

 private:
  double T_ = 1.0;                    // segment length [s]
  double inv_T_ = 1.0;                // 1 / T: no division per evaluation
  std::array<double, 6> b_{};         // coefficients in tau = t / T
  std::array<double, 6> e_{};         // coefficients in u = 1 - tau (used for tau > 1/2)
};

}  // namespace quadtune
