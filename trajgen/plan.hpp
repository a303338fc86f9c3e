#pragma once
// A multi-segment, multi-axis trajectory through waypoints, as a job file gives it (docs/trajectories.md).
//
// Between waypoints k and k+1 every axis (x, y, z, psi) follows its own quintic
// (trajgen/quintic.hpp) over T_k = t_{k+1} - t_k, from (pos_k, vel_k, acc_k) to
// (pos_{k+1}, vel_{k+1}, acc_{k+1}). Adjacent segments share the state of their common
// waypoint, so the plan is C^2 at every joint (jerk may jump there). Velocities and
// accelerations left unset are zero: rest-to-rest minimum-jerk moves, as in the paper.
// Segments are closed on the right (docs/trajectories.md); before the first and after the last waypoint
// the plan holds that waypoint at rest.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trajgen/piecewise_reference.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

struct Waypoint {
  double t = 0.0;                                ///< time [s]
  Eigen::Vector4d pos = Eigen::Vector4d::Zero();  ///< x, y, z [m], psi [rad]
  Eigen::Vector4d vel = Eigen::Vector4d::Zero();  ///< [m/s, m/s, m/s, rad/s]; zero if not given
  Eigen::Vector4d acc = Eigen::Vector4d::Zero();  ///< [m/s^2 ..., rad/s^2]; zero if not given
};

struct PlanSpec {
  std::vector<Waypoint> waypoints;  ///< at least two, times strictly increasing

  /// e.g. "waypoints[2].t = 1.5: must be greater than waypoints[1].t = 2"; nullopt if valid.
  [[nodiscard]] std::optional<std::string> validate() const;
};

class Plan {
 public:
  /// Throws std::invalid_argument with the validate() message when the spec is invalid.
  explicit Plan(PlanSpec spec);

  /// Allocation-free; O(log n) in the number of waypoints.
  [[nodiscard]] Reference at(double t) const noexcept { return pieces_.at(t); }

  [[nodiscard]] double start_time() const noexcept { return pieces_.start_time(); }
  [[nodiscard]] double end_time() const noexcept { return pieces_.end_time(); }
  [[nodiscard]] const PlanSpec& spec() const noexcept { return spec_; }
  [[nodiscard]] const PiecewiseReference& pieces() const noexcept { return pieces_; }

 private:
  PlanSpec spec_;
  PiecewiseReference pieces_;
};

}  // namespace quadtune
