#pragma once
// Attitude kinematics of SPEC §1: "xyz" Euler angles eta = (phi, theta, psi) composing as
// R_IB = Rz(psi) Rx(phi) Ry(theta), and zeta_B = W(eta) deta/dt.
#include "core/types.hpp"

namespace quadtune {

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
