#pragma once
// The trigonometry of one attitude, taken once per controller evaluation (compute() runs
// three times per 1 ms step), and the kinematic matrices of SPEC §1 built from it:
//   W     = [ c_th 0 -c_phi s_th ; 0 1 s_phi ; s_th 0 c_phi c_th ],   zeta = W eta_dot
//   W^-1  = [ c_th 0 s_th ; s_phi s_th / c_phi  1  -s_phi c_th / c_phi ; -s_th / c_phi  0  c_th / c_phi ]
// Same formulas as core/kinematics.cpp, which takes sin/cos anew on every call.
#include "core/kinematics.hpp"
#include "core/sin_cos.hpp"
#include "core/types.hpp"

namespace quadtune {

struct AttitudeTrig {
  double sf, cf, st, ct;  ///< sin/cos of phi and theta

  explicit AttitudeTrig(const Vec3& eta) {
    SinCos f, t;
    sin_cos2(eta[0], eta[1], f, t);
    sf = f.s, cf = f.c, st = t.s, ct = t.c;
  }

  /// From trigonometry already taken (the simulation's, of the measured attitude).
  explicit AttitudeTrig(const EulerTrig& t) : sf(t.sf), cf(t.cf), st(t.st), ct(t.ct) {}

  Mat3 W() const {
    Mat3 W;
    W << ct, 0.0, -cf * st,
         0.0, 1.0, sf,
         st, 0.0, cf * ct;
    return W;
  }

  /// Singular at |phi| = pi/2, which the tilt limit and the divergence check keep away.
  Mat3 W_inverse() const {
    Mat3 Wi;
    Wi << ct, 0.0, st,
          sf * st / cf, 1.0, -sf * ct / cf,
          -st / cf, 0.0, ct / cf;
    return Wi;
  }

  /// dW/dt along eta_dot.
  Mat3 W_dot(const Vec3& eta_dot) const {
    const double fd = eta_dot[0], td = eta_dot[1];
    Mat3 Wd;
    Wd << -st * td, 0.0, sf * st * fd - cf * ct * td,
          0.0, 0.0, cf * fd,
          ct * td, 0.0, -sf * ct * fd - cf * st * td;
    return Wd;
  }

  /// dW/dphi (i = 0) or dW/dtheta (i = 1); W does not depend on psi.
  Mat3 W_partial(int i) const {
    Mat3 D = Mat3::Zero();
    if (i == 0) {
      D(0, 2) = sf * st;
      D(1, 2) = cf;
      D(2, 2) = -sf * ct;
    } else {
      D(0, 0) = -st;
      D(0, 2) = -cf * ct;
      D(2, 0) = ct;
      D(2, 2) = -cf * st;
    }
    return D;
  }
};

}  // namespace quadtune
