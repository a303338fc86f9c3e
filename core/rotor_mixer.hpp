#pragma once
// "+" configuration mixer of SPEC §2. Rotors 1 and 3 spin counter-clockwise (about -b3),
// rotors 2 and 4 clockwise; thrust f_k = b w_k^2, drag torque q_k = d w_k^2:
//   F     = b (w1^2 + w2^2 + w3^2 + w4^2)
//   tau_2 = b L (w4^2 - w2^2)               (roll,  about b1)
//   tau_3 = b L (w3^2 - w1^2)               (pitch, about b2)
//   tau_4 = d (w2^2 + w4^2 - w1^2 - w3^2)   (yaw,   about b3)
#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

enum class ActuatorMode {
  Ideal,    ///< the plant receives the commanded wrench (the paper's setting)
  Clipped,  ///< the plant receives what rotors clipped to [0, w_max^2] produce
};

/// Squared rotor speeds [rad^2/s^2] -> wrench.
Wrench mix(const QuadParams& p, const Vec4& w_sq);

/// Wrench -> squared rotor speeds, unclipped (may be negative or above w_max^2).
Vec4 inverse_mix(const QuadParams& p, const Wrench& u);

/// What the actuators make of a commanded wrench (SPEC §2).
struct ActuatorOutput {
  Wrench applied;              ///< the wrench the plant receives
  Vec4 w_sq = Vec4::Zero();    ///< squared rotor speeds, clipped to [0, w_max^2]
  Vec4 w = Vec4::Zero();       ///< rotor speeds [rad/s], sqrt of w_sq
  bool out_of_range = false;   ///< some unclipped w_k^2 lay outside [0, w_max^2]
};

/// Ideal: applied = command, w_sq clipped for the power model and gyroscopic torque
/// (out_of_range marks the sample infeasible). Clipped: applied = mix(clipped w_sq).
ActuatorOutput actuate(const QuadParams& p, ActuatorMode mode, const Wrench& command);

}  // namespace quadtune
