// Kinematics of docs/model.md#1-frames-and-kinematics: R_IB = Rz(psi) Rx(phi) Ry(theta),
// zeta = W eta_dot and W's derivatives, checked against independent constructions.
#include "core/kinematics.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

Vec3 random_attitude(Rng& rng) {
  return Vec3(2.4 * rng.uniform() - 1.2, 2.4 * rng.uniform() - 1.2, 2.0 * kPi * rng.uniform() - kPi);
}

Vec3 random_rates(Rng& rng) {
  return Vec3(4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 2.0, 4.0 * rng.uniform() - 2.0);
}

void expect_near(const Mat3& a, const Mat3& b, double tol) {
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol) << "a =\n" << a << "\nb =\n" << b;
}

TEST(Kinematics, RotationComposesZXY) {
  Rng rng(derive_seed(1, {1}));
  for (int n = 0; n < 100; ++n) {
    const Vec3 eta = random_attitude(rng);
    const Mat3 expected = (Eigen::AngleAxisd(eta[2], Vec3::UnitZ()) *
                           Eigen::AngleAxisd(eta[0], Vec3::UnitX()) *
                           Eigen::AngleAxisd(eta[1], Vec3::UnitY()))
                              .toRotationMatrix();
    expect_near(rotation_IB(eta), expected, 1e-14);
  }
}

TEST(Kinematics, ThrustAxisIsThirdColumnOfRotation) {
  Rng rng(derive_seed(1, {2}));
  for (int n = 0; n < 100; ++n) {
    const Vec3 eta = random_attitude(rng);
    EXPECT_LE((thrust_axis_I(eta) - rotation_IB(eta).col(2)).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(Kinematics, EulerRateMatrixTimesInverseIsIdentity) {
  Rng rng(derive_seed(1, {3}));
  for (int n = 0; n < 100; ++n) {
    const Vec3 eta = random_attitude(rng);
    expect_near(euler_rate_matrix(eta) * euler_rate_matrix_inverse(eta), Mat3::Identity(), 1e-13);
    EXPECT_NEAR(euler_rate_matrix(eta).determinant(), std::cos(eta[0]), 1e-14);
  }
}

// zeta_B is defined by skew(zeta_B) = R^T dR/dt; W must reproduce it for this R.
TEST(Kinematics, EulerRateMatrixGivesBodyAngularVelocity) {
  Rng rng(derive_seed(1, {4}));
  const double eps = 1e-6;
  for (int n = 0; n < 50; ++n) {
    const Vec3 eta = random_attitude(rng);
    const Vec3 eta_dot = random_rates(rng);
    const Mat3 R_dot = (rotation_IB(eta + eps * eta_dot) - rotation_IB(eta - eps * eta_dot)) / (2 * eps);
    const Mat3 S = rotation_IB(eta).transpose() * R_dot;
    const Vec3 zeta_fd(S(2, 1), S(0, 2), S(1, 0));
    EXPECT_LE((euler_rate_matrix(eta) * eta_dot - zeta_fd).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(Kinematics, EulerRateMatrixDotMatchesFiniteDifferences) {
  Rng rng(derive_seed(1, {5}));
  const double eps = 1e-6;
  for (int n = 0; n < 50; ++n) {
    const Vec3 eta = random_attitude(rng);
    const Vec3 eta_dot = random_rates(rng);
    const Mat3 fd = (euler_rate_matrix(eta + eps * eta_dot) - euler_rate_matrix(eta - eps * eta_dot)) / (2 * eps);
    expect_near(euler_rate_matrix_dot(eta, eta_dot), fd, 1e-8);
  }
}

TEST(Kinematics, EulerRateMatrixPartialsMatchFiniteDifferences) {
  Rng rng(derive_seed(1, {6}));
  const double eps = 1e-6;
  for (int n = 0; n < 50; ++n) {
    const Vec3 eta = random_attitude(rng);
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = eps * Vec3::Unit(i);
      const Mat3 fd = (euler_rate_matrix(eta + e) - euler_rate_matrix(eta - e)) / (2 * eps);
      expect_near(euler_rate_matrix_partial(eta, i), fd, 1e-9);
    }
  }
}

TEST(Kinematics, YawAlignedThrustAxisIsB) {
  Rng rng(derive_seed(1, {7}));
  for (int n = 0; n < 100; ++n) {
    const Vec3 eta = random_attitude(rng);
    const double sf = std::sin(eta[0]), cf = std::cos(eta[0]);
    const double st = std::sin(eta[1]), ct = std::cos(eta[1]);
    const double ss = std::sin(eta[2]), cs = std::cos(eta[2]);
    Mat3 A;
    A << cs, ss, 0.0, ss, -cs, 0.0, 0.0, 0.0, 1.0;
    const Vec3 b(st, sf * ct, cf * ct);
    EXPECT_LE((A.transpose() * rotation_IB(eta) * Vec3::UnitZ() - b).cwiseAbs().maxCoeff(), 1e-14);
  }
}

}  // namespace
}  // namespace quadtune
