#pragma once
// "+" configuration mixer of SPEC §2. Rotors 1 and 3 spin counter-clockwise (about -b3),
// rotors 2 and 4 clockwise; thrust f_k = b w_k^2, drag torque q_k = d w_k^2:
//   F     = b (w1^2 + w2^2 + w3^2 + w4^2)
//   tau_2 = b L (w4^2 - w2^2)               (roll,  about b1)
//   tau_3 = b L (w3^2 - w1^2)               (pitch, about b2)
//   tau_4 = d (w2^2 + w4^2 - w1^2 - w3^2)   (yaw,   about b3)
#include <cmath>

#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

enum class ActuatorMode {
  Ideal,    ///< the plant receives the commanded wrench (the paper's setting)
  Clipped,  ///< the plant receives what rotors clipped to [0, w_max^2] produce
};

// The three functions below run at every solver stage: inline, so the simulation's
// right-hand side compiles into one piece.

/// Squared rotor speeds [rad^2/s^2] -> wrench.
inline Wrench mix(const QuadParams& p, const Vec4& w_sq) {
  Wrench u;
  u.F = p.b * w_sq.sum();
  u.tau_B = Vec3(p.b * p.L * (w_sq[3] - w_sq[1]),
                 p.b * p.L * (w_sq[2] - w_sq[0]),
                 p.d * (w_sq[1] + w_sq[3] - w_sq[0] - w_sq[2]));
  return u;
}

/// Wrench -> squared rotor speeds, unclipped (may be negative or above w_max^2).
inline Vec4 inverse_mix(const QuadParams& p, const Wrench& u) {
  // With s = F/b, a = tau_2/(bL), c = tau_3/(bL), e = tau_4/d the pair sums are
  // w1^2 + w3^2 = (s - e)/2 and w2^2 + w4^2 = (s + e)/2; the differences are c and a.
  const double s = u.F / p.b;
  const double a = u.tau_B[0] / (p.b * p.L);
  const double c = u.tau_B[1] / (p.b * p.L);
  const double e = u.tau_B[2] / p.d;
  const double odd = 0.25 * (s - e);   // (w1^2 + w3^2) / 2
  const double even = 0.25 * (s + e);  // (w2^2 + w4^2) / 2
  return Vec4(odd - 0.5 * c, even - 0.5 * a, odd + 0.5 * c, even + 0.5 * a);
}

/// What the actuators make of a commanded wrench (SPEC §2).
struct ActuatorOutput {
  Wrench applied;              ///< the wrench the plant receives
  Vec4 w_sq = Vec4::Zero();    ///< squared rotor speeds, clipped to [0, w_max^2]
  Vec4 w = Vec4::Zero();       ///< rotor speeds [rad/s], sqrt of w_sq
  bool out_of_range = false;   ///< some unclipped w_k^2 lay outside [0, w_max^2]
};

/// Ideal: applied = command, w_sq clipped for the power model and gyroscopic torque
/// (out_of_range marks the sample infeasible). Clipped: applied = mix(clipped w_sq).
inline ActuatorOutput actuate(const QuadParams& p, ActuatorMode mode, const Wrench& command) {
  const double w_sq_max = p.w_max * p.w_max;
  const Vec4 raw = inverse_mix(p, command);
  ActuatorOutput out;
  for (int k = 0; k < 4; ++k) {
    // Written so that a NaN command counts as out of range and clips to 0.
    const bool in_range = raw[k] >= 0.0 && raw[k] <= w_sq_max;
    if (!in_range) out.out_of_range = true;
    out.w_sq[k] = in_range ? raw[k] : (raw[k] > w_sq_max ? w_sq_max : 0.0);
    out.w[k] = std::sqrt(out.w_sq[k]);
  }
  out.applied = mode == ActuatorMode::Ideal ? command : mix(p, out.w_sq);
  return out;
}

}  // namespace quadtune
