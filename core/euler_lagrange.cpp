#include "core/euler_lagrange.hpp"

#include "core/kinematics.hpp"

namespace quadtune {

Mat3 lagrangian_inertia(const Mat3& I, const Vec3& eta) {
  const Mat3 W = euler_rate_matrix(eta);
  return W.transpose() * I * W;
}

EulerLagrangeTerms euler_lagrange_terms(const Mat3& I, const Vec3& eta, const Vec3& eta_dot) {
  const Mat3 W = euler_rate_matrix(eta);
  const Mat3 IW = I * W;
  EulerLagrangeTerms out;
  out.M = W.transpose() * IW;
  // dM/deta_i = dW_i^T I W + W^T I dW_i; M does not depend on psi, so dM/dpsi = 0.
  Mat3 dM[3];
  for (int i = 0; i < 2; ++i) {
    const Mat3 dWi = euler_rate_matrix_partial(eta, i);
    const Mat3 A = dWi.transpose() * IW;
    dM[i] = A + A.transpose();
  }
  dM[2].setZero();
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) {
      double c = 0.0;
      for (int i = 0; i < 3; ++i)
        c += 0.5 * (dM[i](k, j) + dM[j](k, i) - dM[k](i, j)) * eta_dot[i];
      out.C(k, j) = c;
    }
  }
  return out;
}

}  // namespace quadtune
