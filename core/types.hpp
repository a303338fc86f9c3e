#pragma once
// Fixed-size Eigen types shared by the whole core. Fixed sizes keep the simulation hot
// loop free of heap allocation.
#include <Eigen/Core>

namespace quadtune {

using Vec2 = Eigen::Matrix<double, 2, 1>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

inline constexpr double kPi = 3.14159265358979323846;

/// Rigid-body state of the vehicle (SPEC §1). Frames in the names: `_I` inertial, `_B` body.
struct RigidState {
  Vec3 r_I = Vec3::Zero();     ///< position [m]
  Vec3 v_I = Vec3::Zero();     ///< velocity [m/s]
  Vec3 eta = Vec3::Zero();     ///< roll, pitch, yaw (phi, theta, psi) [rad]
  Vec3 zeta_B = Vec3::Zero();  ///< body angular velocity (p, q, r) [rad/s]
};

/// The wrench a controller commands: total thrust along b3 and body torques.
struct Wrench {
  double F = 0.0;                ///< total thrust [N]
  Vec3 tau_B = Vec3::Zero();     ///< (tau_2, tau_3, tau_4) roll, pitch, yaw torques [N m]
};

}  // namespace quadtune
