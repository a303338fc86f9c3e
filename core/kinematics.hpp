#pragma once
// Attitude kinematics (docs/model.md#1-frames-and-kinematics): "xyz" Euler angles
// eta = (phi, theta, psi) composing as R_IB = Rz(psi) Rx(phi) Ry(theta), and
// zeta_B = W(eta) deta/dt with
//   W    = [ c_th 0 -c_phi s_th ; 0 1 s_phi ; s_th 0 c_phi c_th ]
//   W^-1 = [ c_th 0 s_th ; s_phi s_th / c_phi  1  -s_phi c_th / c_phi ;
//            -s_th / c_phi  0  c_th / c_phi ]
// Every formula of these matrices is written once, on EulerTrig, so the simulation, the
// controllers and the reference forms below cannot drift apart. The plant's own W^-1 zeta
// (core/plant.hpp) is a different summation of the same rows and gives other bits; it stays
// there because the results are pinned to it.
#include <type_traits>

#include "core/sin_cos.hpp"
#include "core/types.hpp"

namespace quadtune {

/// sin and cos of the three Euler angles, taken once per right-hand-side evaluation and shared
/// by the measurement (W^-1 zeta), the plant, the power (thrust axis) and the controllers:
/// sin/cos are the largest single cost of a simulation step. From sin_cos() (within 1 ulp of
/// std::sin/cos).
template <class T>
struct EulerTrigOf {
  T sf, cf, st, ct, ss, cs;  ///< sin/cos of phi, theta, psi

  explicit EulerTrigOf(const Vec3Of<T>& eta) {
    SinCosOf<T> f, t;
    sin_cos2(eta[0], eta[1], f, t);
    const SinCosOf<T> p = sin_cos(eta[2]);
    sf = f.s, cf = f.c, st = t.s, ct = t.c, ss = p.s, cs = p.c;
  }

  /// W(eta); it does not depend on psi, and det W = c_phi.
  Mat3Of<T> W() const {
    Mat3Of<T> m;
    m << ct, 0.0, -cf * st,
         0.0, 1.0, sf,
         st, 0.0, cf * ct;
    return m;
  }

  /// dW/dt along eta_dot.
  Mat3Of<T> W_dot(const Vec3Of<T>& eta_dot) const {
    const T fd = eta_dot[0], td = eta_dot[1];
    Mat3Of<T> m;
    m << -st * td, 0.0, sf * st * fd - cf * ct * td,
         0.0, 0.0, cf * fd,
         ct * td, 0.0, -sf * ct * fd - cf * st * td;
    return m;
  }
};
using EulerTrig = EulerTrigOf<double>;

/// Third column of R_IB: the thrust direction b3 in {I}.
template <class T>
inline Vec3Of<T> thrust_axis_I(const EulerTrigOf<T>& tr) {
  return Vec3Of<T>(tr.cs * tr.st + tr.ct * tr.sf * tr.ss, tr.ss * tr.st - tr.ct * tr.sf * tr.cs,
              tr.cf * tr.ct);
}

/// W^-1 zeta_B: the rows of W^-1 above written out with the products in the same order (the
/// zero entries dropped). Singular at |phi| = pi/2, which the tilt limit and the divergence
/// check keep away. Always inlined: the simulation calls it at every stage from several
/// instantiations of its loop.
template <class T>
[[gnu::always_inline]] inline Vec3Of<T> euler_rates(
    const EulerTrigOf<T>& tr, const std::type_identity_t<Vec3Of<T>>& zeta_B) {
  const T z0 = zeta_B[0], z1 = zeta_B[1], z2 = zeta_B[2];
  return Vec3Of<T>(tr.ct * z0 + tr.st * z2,
              tr.sf * tr.st / tr.cf * z0 + z1 + -tr.sf * tr.ct / tr.cf * z2,
              -tr.st / tr.cf * z0 + tr.ct / tr.cf * z2);
}

inline Vec3 thrust_axis_I(const Vec3& eta) { return thrust_axis_I(EulerTrig(eta)); }

// Reference forms: full 3x3 matrices from the angles, for the tests and the dense
// Euler–Lagrange model (core/euler_lagrange.hpp) that check the hot path's written-out forms
// against them. Nothing in a simulation calls them.

/// R_IB(eta) = Rz(psi) Rx(phi) Ry(theta), body to inertial frame.
Mat3 rotation_IB(const Vec3& eta);

/// W(eta): zeta_B = W(eta) eta_dot.
inline Mat3 euler_rate_matrix(const Vec3& eta) { return EulerTrig(eta).W(); }

/// W(eta)^-1 as a matrix, singular at |phi| = pi/2.
Mat3 euler_rate_matrix_inverse(const Vec3& eta);

/// dW/dt along eta_dot.
inline Mat3 euler_rate_matrix_dot(const Vec3& eta, const Vec3& eta_dot) {
  return EulerTrig(eta).W_dot(eta_dot);
}

/// dW/d(eta_i) for i = 0 (phi), 1 (theta), 2 (psi, always zero).
Mat3 euler_rate_matrix_partial(const Vec3& eta, int i);

}  // namespace quadtune
