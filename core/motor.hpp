#pragma once
// Quasi-static DC motor model of docs/model.md#2-plant, per rotor:
//   i_k = (d w_k^2 + c_v w_k) / k_m,   Pe = sum_k R_a i_k^2.
// The rotor-inertia current I_r dw_k/dt / k_m is left out while rotors are instantaneous.
#include <type_traits>

#include "core/params.hpp"
#include "core/reductions.hpp"
#include "core/types.hpp"

namespace quadtune {

/// Motor currents [A] from rotor speeds w [rad/s] and their squares. Inline: every stage.
template <class T>
inline Vec4Of<T> motor_currents(const QuadParamsOf<T>& p, const std::type_identity_t<Vec4Of<T>>& w,
                                const std::type_identity_t<Vec4Of<T>>& w_sq) {
  return (p.d * w_sq + p.c_v * w) / p.k_m;
}

/// Electrical power [W] dissipated in the armatures, sum_k R_a i_k^2.
template <class T>
inline T electrical_power(const QuadParamsOf<T>& p,
                          const std::type_identity_t<Vec4Of<T>>& currents) {
  return p.R_a * squared_norm4(currents);
}

/// Electrical power [W] of a level hover of vehicle p (all rotors at mg/(4b)).
double hover_electrical_power(const QuadParams& p);

}  // namespace quadtune
