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

// The same over a number type T: double for one simulation, Lanes<W> (core/lanes.hpp)
// for W simulations in lockstep. The hot loop is written once over T.
template <class T>
using Vec2Of = Eigen::Matrix<T, 2, 1>;
template <class T>
using Vec3Of = Eigen::Matrix<T, 3, 1>;
template <class T>
using Vec4Of = Eigen::Matrix<T, 4, 1>;
template <class T>
using Mat3Of = Eigen::Matrix<T, 3, 3>;

inline constexpr double kPi = 3.14159265358979323846;

/// Rigid-body state of the vehicle (docs/model.md#1-frames-and-kinematics). Frames in the names: `_I` inertial, `_B` body.
template <class T>
struct RigidStateOf {
  Vec3Of<T> r_I = Vec3Of<T>::Zero();     ///< position [m]
  Vec3Of<T> v_I = Vec3Of<T>::Zero();     ///< velocity [m/s]
  Vec3Of<T> eta = Vec3Of<T>::Zero();     ///< roll, pitch, yaw (phi, theta, psi) [rad]
  Vec3Of<T> zeta_B = Vec3Of<T>::Zero();  ///< body angular velocity (p, q, r) [rad/s]
};
using RigidState = RigidStateOf<double>;

/// The wrench a controller commands: total thrust along b3 and body torques.
template <class T>
struct WrenchOf {
  T F = T(0.0);                           ///< total thrust [N]
  Vec3Of<T> tau_B = Vec3Of<T>::Zero();    ///< (tau_2, tau_3, tau_4) roll, pitch, yaw torques [N m]
};
using Wrench = WrenchOf<double>;

}  // namespace quadtune
