#pragma once
// Two independent divisions or square roots of the scalar path in one SSE2 instruction.
//
// The closed loop's right-hand side is long chains of divisions and square roots (W^-1 zeta,
// the inverse mixer, the rotor speeds, the thrust): the divider, not the adders, bounds a
// scalar run's stage. divpd and sqrtpd take about the divider time of one divsd or sqrtsd
// and round each half correctly, so a pair gives exactly the bits of the two scalar
// operations (IEEE 754: one correctly rounded result per operation, whatever the register).
// For Lanes<W> each operand already fills a register, and the pair is two lane operations.
#include "core/lanes.hpp"

namespace quadtune {
inline namespace QUADTUNE_LANE_ISA {

/// (q0, q1) = (a0 / b0, a1 / b1).
template <class T>
inline void divide_pair(T a0, T b0, T a1, T b1, T& q0, T& q1) {
  if constexpr (std::is_same_v<T, double>) {
    using V = Lanes<2>::V;
    const V q = V{a0, a1} / V{b0, b1};
    q0 = q[0];
    q1 = q[1];
  } else {
    q0 = a0 / b0;
    q1 = a1 / b1;
  }
}

/// (r0, r1) = (sqrt a0, sqrt a1).
template <class T>
inline void sqrt_pair(T a0, T a1, T& r0, T& r1) {
  if constexpr (std::is_same_v<T, double>) {
    const Lanes<2> r = sqrt_of(Lanes<2>::of(Lanes<2>::V{a0, a1}));
    r0 = r[0];
    r1 = r[1];
  } else {
    r0 = sqrt_of(a0);
    r1 = sqrt_of(a1);
  }
}

}  // namespace QUADTUNE_LANE_ISA
}  // namespace quadtune
