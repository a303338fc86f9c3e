#pragma once
// Quasi-static DC motor model of SPEC §2, per rotor:
//   i_k = (d w_k^2 + c_v w_k) / k_m,   Pe = sum_k R_a i_k^2.
// The rotor-inertia current I_r dw_k/dt / k_m is left out while rotors are instantaneous.
#include "core/params.hpp"
#include "core/types.hpp"

namespace quadtune {

/// Motor currents [A] from rotor speeds w [rad/s] and their squares. Inline: every stage.
inline Vec4 motor_currents(const QuadParams& p, const Vec4& w, const Vec4& w_sq) {
  return (p.d * w_sq + p.c_v * w) / p.k_m;
}

/// Electrical power [W] dissipated in the armatures, sum_k R_a i_k^2.
inline double electrical_power(const QuadParams& p, const Vec4& currents) {
  return p.R_a * currents.squaredNorm();
}

/// Electrical power [W] of a level hover of vehicle p (all rotors at mg/(4b)).
double hover_electrical_power(const QuadParams& p);

}  // namespace quadtune
