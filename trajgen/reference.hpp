#pragma once
// The one reference type every trajectory returns and every controller reads.
#include <Eigen/Core>

namespace quadtune {

struct Reference {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();   ///< r_d [m]
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();   ///< dr_d/dt [m/s]
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();   ///< d2r_d/dt2 [m/s^2]
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();  ///< d3r_d/dt3 [m/s^3]
  double psi = 0.0;        ///< yaw psi_d [rad]
  double psi_dot = 0.0;    ///< [rad/s]
  double psi_ddot = 0.0;   ///< [rad/s^2]
  double psi_dddot = 0.0;  ///< [rad/s^3]
};

}  // namespace quadtune
