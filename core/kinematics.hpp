#pragma once
// Attitude kinematics of SPEC §1: "xyz" Euler angles eta = (phi, theta, psi) composing as
// R_IB = Rz(psi) Rx(phi) Ry(theta), and zeta_B = W(eta) deta/dt.
#include "core/sin_cos.hpp"
#include "core/types.hpp"

namespace quadtune {

/// sin and cos of the three Euler angles, taken once per right-hand-side evaluation and shared
/// by the measurement (W^-1 zeta), the plant and the power (thrust axis): sin/cos are the
/// largest single cost of a simulation step. From sin_cos() (within 1 ulp of std::sin/cos).
struct EulerTrig {
  double sf, cf, st, ct, ss, cs;  ///< sin/cos of phi, theta, psi

  explicit EulerTrig(const Vec3& eta) {
    SinCos f, t;
    sin_cos2(eta[0], eta[1], f, t);
    const SinCos p = sin_cos(eta[2]);
    sf = f.s, cf = f.c, st = t.s, ct = t.c, ss = p.s, cs = p.c;
  }
};

/// thrust_axis_I(eta) from trigonometry already taken.
inline Vec3 thrust_axis_I(const EulerTrig& tr) {
  return Vec3(tr.cs * tr.st + tr.ct * tr.sf * tr.ss, tr.ss * tr.st - tr.ct * tr.sf * tr.cs,
              tr.cf * tr.ct);
}

/// euler_rate_matrix_inverse(eta) * zeta_B from trigonometry already taken: the rows of W^-1
/// written out with the products in the same order (the zero entries dropped). Always inlined:
/// the simulation calls it at every stage from several instantiations of its loop.
[[gnu::always_inline]] inline Vec3 euler_rates(const EulerTrig& tr, const Vec3& zeta_B) {
  const double z0 = zeta_B[0], z1 = zeta_B[1], z2 = zeta_B[2];
  return Vec3(tr.ct * z0 + tr.st * z2,
              tr.sf * tr.st / tr.cf * z0 + z1 + -tr.sf * tr.ct / tr.cf * z2,
              -tr.st / tr.cf * z0 + tr.ct / tr.cf * z2);
}

/// Rotation from body to inertial frame, R_IB(eta) = Rz(psi) Rx(phi) Ry(theta).
Mat3 rotation_IB(const Vec3& eta);

/// Third column of R_IB: the thrust direction b3 in {I}. Cheaper than the full matrix.
Vec3 thrust_axis_I(const Vec3& eta);

/// zeta_B = W(eta) eta_dot. W depends on phi and theta only; det W = cos(phi).
Mat3 euler_rate_matrix(const Vec3& eta);

/// W(eta)^-1, singular at |phi| = pi/2.
Mat3 euler_rate_matrix_inverse(const Vec3& eta);

/// dW/dt along eta_dot.
Mat3 euler_rate_matrix_dot(const Vec3& eta, const Vec3& eta_dot);

/// dW/d(eta_i) for i = 0 (phi), 1 (theta), 2 (psi, always zero).
Mat3 euler_rate_matrix_partial(const Vec3& eta, int i);

}  // namespace quadtune
