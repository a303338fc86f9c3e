#pragma once
// Classic Runge–Kutta, fixed step, fourth order:
//
//   k1 = f(t, x)
//   k2 = f(t + h/2, x + h/2 k1)
//   k3 = f(t + h/2, x + h/2 k2)
//   k4 = f(t + h,   x + h k3)
//   x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//
//   Butcher tableau     0   |
//                      1/2  | 1/2
//                      1/2  | 0    1/2
//                       1   | 0    0    1
//                      -----+--------------------
//                           | 1/6  1/3  1/3  1/6
//
// As for bs3_step, the caller may supply k1 = f(t, x) (the simulation records outputs at
// stage 1). F is called as f(double t, const X& x) -> StateVec<N>.
#include "core/integrators/integrator.hpp"

namespace quadtune {

template <class X, class F>
X rk4_step(const F& f, double t, double h, const X& x, const X& k1) {
  const double half = 0.5 * h;
  const X x2 = x + half * k1;
  const X k2 = f(t + half, x2);
  const X x3 = x + half * k2;
  const X k3 = f(t + half, x3);
  const X x4 = x + h * k3;
  const X k4 = f(t + h, x4);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

template <class X, class F>
X rk4_step(const F& f, double t, double h, const X& x) {
  const X k1 = f(t, x);
  return rk4_step(f, t, h, x, k1);
}

}  // namespace quadtune
