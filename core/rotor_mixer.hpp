#pragma once
// "+" configuration mixer of docs/model.md#2-plant. Rotors 1 and 3 spin counter-clockwise (about -b3),
// rotors 2 and 4 clockwise; thrust f_k = b w_k^2, drag torque q_k = d w_k^2:
//   F     = b (w1^2 + w2^2 + w3^2 + w4^2)
//   tau_2 = b L (w4^2 - w2^2)               (roll,  about b1)
//   tau_3 = b L (w3^2 - w1^2)               (pitch, about b2)
//   tau_4 = d (w2^2 + w4^2 - w1^2 - w3^2)   (yaw,   about b3)
#include <cmath>

#include <type_traits>

#include "core/params.hpp"
#include "core/reductions.hpp"
#include "core/lanes.hpp"
#include "core/paired.hpp"
#include "core/types.hpp"

namespace quadtune {

enum class ActuatorMode {
  Ideal,    ///< the plant receives the commanded wrench (the paper's setting)
  Clipped,  ///< the plant receives what rotors clipped to [0, w_max^2] produce
};

// The three functions below run at every solver stage: inline, so the simulation's
// right-hand side compiles into one piece.

/// Squared rotor speeds [rad^2/s^2] -> wrench.
template <class T>
inline WrenchOf<T> mix(const QuadParamsOf<T>& p, const std::type_identity_t<Vec4Of<T>>& w_sq) {
  WrenchOf<T> u;
  u.F = p.b * sum4(w_sq);
  u.tau_B = Vec3Of<T>(p.b * p.L * (w_sq[3] - w_sq[1]),
                 p.b * p.L * (w_sq[2] - w_sq[0]),
                 p.d * (w_sq[1] + w_sq[3] - w_sq[0] - w_sq[2]));
  return u;
}

/// Wrench -> squared rotor speeds, unclipped (may be negative or above w_max^2).
template <class T>
inline Vec4Of<T> inverse_mix(const QuadParamsOf<T>& p, const WrenchOf<T>& u) {
  // With s = F/b, a = tau_2/(bL), c = tau_3/(bL), e = tau_4/d the pair sums are
  // w1^2 + w3^2 = (s - e)/2 and w2^2 + w4^2 = (s + e)/2; the differences are c and a.
  const T bL = p.b * p.L;
  T s, a, c, e;
  divide_pair(u.F, p.b, T(u.tau_B[2]), p.d, s, e);
  divide_pair(T(u.tau_B[0]), bL, T(u.tau_B[1]), bL, a, c);
  const T odd = 0.25 * (s - e);   // (w1^2 + w3^2) / 2
  const T even = 0.25 * (s + e);  // (w2^2 + w4^2) / 2
  return Vec4Of<T>(odd - 0.5 * c, even - 0.5 * a, odd + 0.5 * c, even + 0.5 * a);
}

/// What the actuators make of a commanded wrench (docs/model.md#2-plant).
template <class T>
struct ActuatorOutputOf {
  WrenchOf<T> applied;                    ///< the wrench the plant receives
  Vec4Of<T> w_sq = Vec4Of<T>::Zero();     ///< squared rotor speeds, clipped to [0, w_max^2]
  Vec4Of<T> w = Vec4Of<T>::Zero();        ///< rotor speeds [rad/s], sqrt of w_sq
  MaskOf<T> out_of_range{};               ///< some unclipped w_k^2 lay outside [0, w_max^2]
};
using ActuatorOutput = ActuatorOutputOf<double>;

/// Ideal: applied = command, w_sq clipped for the power model and gyroscopic torque
/// (out_of_range marks the sample infeasible). Clipped: applied = mix(clipped w_sq).
template <class T>
inline ActuatorOutputOf<T> actuate(const QuadParamsOf<T>& p, ActuatorMode mode,
                                   const WrenchOf<T>& command) {
  const T w_sq_max = p.w_max * p.w_max;
  const Vec4Of<T> raw = inverse_mix(p, command);
  const T zero(0.0);
  ActuatorOutputOf<T> out;
  for (int k = 0; k < 4; ++k) {
    // Written so that a NaN command counts as out of range and clips to 0.
    const MaskOf<T> in_range = raw[k] >= zero && raw[k] <= w_sq_max;
    out.out_of_range = out.out_of_range || !in_range;
    out.w_sq[k] = select(in_range, raw[k], select(raw[k] > w_sq_max, w_sq_max, zero));
  }
  sqrt_pair(T(out.w_sq[0]), T(out.w_sq[1]), out.w[0], out.w[1]);
  sqrt_pair(T(out.w_sq[2]), T(out.w_sq[3]), out.w[2], out.w[3]);
  out.applied = mode == ActuatorMode::Ideal ? command : mix(p, out.w_sq);
  return out;
}

}  // namespace quadtune
