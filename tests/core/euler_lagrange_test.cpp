// The Euler–Lagrange attitude model (docs/model.md#2-plant): structural properties of M_o and C_o,
// and agreement with the Newton–Euler plant. Unequal inertias are used next to the paper's equal
// ones, because equal inertias make zeta x I zeta vanish and hide errors.
#include "core/euler_lagrange.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "core/kinematics.hpp"
#include "core/params.hpp"
#include "core/plant.hpp"
#include "core/rng.hpp"

namespace quadtune {
namespace {

Vec3 random_attitude(Rng& rng) {
  return Vec3(2.4 * rng.uniform() - 1.2, 2.4 * rng.uniform() - 1.2, 2.0 * kPi * rng.uniform() - kPi);
}

Vec3 random_vec(Rng& rng, double amplitude) {
  return Vec3(amplitude * (2 * rng.uniform() - 1), amplitude * (2 * rng.uniform() - 1),
              amplitude * (2 * rng.uniform() - 1));
}

const Mat3 kInertias[] = {
    Vec3(5.136e-3, 5.136e-3, 5.136e-3).asDiagonal(),
    Vec3(1e-3, 2e-3, 3e-3).asDiagonal(),
};

TEST(EulerLagrange, InertiaMatrixIsSymmetricPositiveDefinite) {
  Rng rng(derive_seed(2, {1}));
  for (const Mat3& I : kInertias) {
    for (int n = 0; n < 200; ++n) {
      const Vec3 eta = random_attitude(rng);
      const Mat3 M = lagrangian_inertia(I, eta);
      EXPECT_LE((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-18);
      const Eigen::LLT<Mat3> llt(M);
      EXPECT_EQ(llt.info(), Eigen::Success) << "eta = " << eta.transpose();
      EXPECT_LE((euler_lagrange_terms(I, eta, Vec3::Zero()).M - M).cwiseAbs().maxCoeff(), 1e-18);
    }
  }
}

TEST(EulerLagrange, InertiaRateMinusTwiceCoriolisIsSkewSymmetric) {
  Rng rng(derive_seed(2, {2}));
  const double eps = 1e-6;
  for (const Mat3& I : kInertias) {
    for (int n = 0; n < 200; ++n) {
      const Vec3 eta = random_attitude(rng);
      const Vec3 eta_dot = random_vec(rng, 3.0);
      const Mat3 M_dot =
          (lagrangian_inertia(I, eta + eps * eta_dot) - lagrangian_inertia(I, eta - eps * eta_dot)) / (2 * eps);
      const Mat3 N = M_dot - 2.0 * euler_lagrange_terms(I, eta, eta_dot).C;
      EXPECT_LE((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-9 * I.maxCoeff())
          << "eta = " << eta.transpose() << ", eta_dot = " << eta_dot.transpose();
    }
  }
}

TEST(EulerLagrange, CoriolisTermEqualsNewtonEulerTermsProjected) {
  Rng rng(derive_seed(2, {3}));
  for (const Mat3& I : kInertias) {
    for (int n = 0; n < 200; ++n) {
      const Vec3 eta = random_attitude(rng);
      const Vec3 eta_dot = random_vec(rng, 3.0);
      const Mat3 W = euler_rate_matrix(eta);
      const Vec3 zeta = W * eta_dot;
      const Vec3 expected =
          W.transpose() * (I * euler_rate_matrix_dot(eta, eta_dot) * eta_dot + zeta.cross(I * zeta));
      const Vec3 got = euler_lagrange_terms(I, eta, eta_dot).C * eta_dot;
      // Both sides scale as |I| |eta_dot|^2.
      EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-13 * I.maxCoeff() * (1.0 + eta_dot.squaredNorm()));
    }
  }
}

TEST(EulerLagrange, LagrangianFormReproducesNewtonEulerMotion) {
  Rng rng(derive_seed(2, {4}));
  for (const Mat3& I : kInertias) {
    QuadParams p;
    p.Ixx = I(0, 0);
    p.Iyy = I(1, 1);
    p.Izz = I(2, 2);
    const Plant plant(p, PlantOptions{});
    for (int n = 0; n < 200; ++n) {
      RigidState x;
      x.eta = random_attitude(rng);
      const Vec3 eta_dot = random_vec(rng, 3.0);
      const Mat3 W = euler_rate_matrix(x.eta);
      x.zeta_B = W * eta_dot;
      Wrench u;
      u.F = 2.0;
      u.tau_B = random_vec(rng, 0.05);

      const RigidStateDerivative d = plant.derivative(x, u, Vec4::Zero());
      const Vec3 eta_ddot_ne =
          euler_rate_matrix_inverse(x.eta) * (d.zeta_dot - euler_rate_matrix_dot(x.eta, eta_dot) * eta_dot);

      const EulerLagrangeTerms el = euler_lagrange_terms(I, x.eta, eta_dot);
      const Vec3 eta_ddot_el = el.M.lu().solve(W.transpose() * u.tau_B - el.C * eta_dot);

      EXPECT_LE((eta_ddot_el - eta_ddot_ne).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + eta_ddot_ne.norm()))
          << "eta = " << x.eta.transpose() << ", eta_dot = " << eta_dot.transpose();
      EXPECT_LE((d.eta_dot - eta_dot).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + eta_dot.norm()));
    }
  }
}

}  // namespace
}  // namespace quadtune
