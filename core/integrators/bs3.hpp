#pragma once
// Bogacki–Shampine 3(2), fixed step (MATLAB/Simulink "ode3"), third order:
//
//   k1 = f(t, x)
//   k2 = f(t + h/2,  x + h/2 k1)
//   k3 = f(t + 3h/4, x + 3h/4 k2)
//   x(t + h) = x + h (2/9 k1 + 1/3 k2 + 4/9 k3)
//
//   Butcher tableau     0   |
//                      1/2  | 1/2
//                      3/4  | 0    3/4
//                      -----+----------------
//                           | 2/9  1/3  4/9
//
// The embedded second-order solution (and the FSAL stage f(t + h, x(t + h))) are not used:
// the step is fixed. The simulation evaluates stage 1 itself, because it records its outputs
// there, and passes it in as k1; the overload without k1 computes it.
// F is called as f(double t, const X& x) -> StateVec<N>.
#include "core/integrators/integrator.hpp"

namespace quadtune {

template <class X, class F>
X bs3_step(const F& f, double t, double h, const X& x, const X& k1) {
  const X x2 = x + (0.5 * h) * k1;
  const X k2 = f(t + 0.5 * h, x2);
  const X x3 = x + (0.75 * h) * k2;
  const X k3 = f(t + 0.75 * h, x3);
  return x + h * ((2.0 / 9.0) * k1 + (1.0 / 3.0) * k2 + (4.0 / 9.0) * k3);
}

template <class X, class F>
X bs3_step(const F& f, double t, double h, const X& x) {
  const X k1 = f(t, x);
  return bs3_step(f, t, h, x, k1);
}

}  // namespace quadtune
