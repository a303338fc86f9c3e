#pragma once
// The px4 tasks (docs/px4.md#tasks): hover recovery, a 1 m step, a quintic point-to-point move
// and a climbing helix, with references in NED. A task's duration is a default a job may change;
// its reference does not depend on it (a longer run holds the goal or keeps climbing).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace quadtune::px4 {

enum class Task { hover, step, p2p, helix };

/// "px4-hover", "px4-step", "px4-p2p", "px4-helix".
[[nodiscard]] std::string_view task_name(Task task);
/// nullopt for any other name.
[[nodiscard]] std::optional<Task> parse_task(std::string_view name);
[[nodiscard]] const std::vector<Task>& all_tasks();

/// The trajectory setpoint handed to PX4 at one instant (double here; the controller rounds it
/// to float32). NaN entries are absent, as in PX4's trajectory_setpoint.
struct Setpoint {
  Eigen::Vector3d position;      ///< NED [m]
  Eigen::Vector3d velocity;      ///< NED feed-forward [m/s]
  Eigen::Vector3d acceleration;  ///< NED feed-forward [m/s^2]
  double yaw = 0.0;              ///< [rad]
  double yaw_rate = 0.0;         ///< [rad/s] (NaN: none)
};

struct TaskStart {
  Eigen::Vector3d position;  ///< NED [m]
  double yaw = 0.0;          ///< [rad]
};

[[nodiscard]] double default_duration(Task task);  ///< [s]
[[nodiscard]] TaskStart task_start(Task task);
/// The setpoint at time t [s]. For px4-step, `t` decides the branch: the run's scoring passes the
/// midpoint of a plant step so that the jump at 1 s is not smeared.
[[nodiscard]] Setpoint task_setpoint(Task task, double t);
/// The reference position the metrics compare with at time t (the setpoint's position).
[[nodiscard]] Eigen::Vector3d task_reference(Task task, double t);

}  // namespace quadtune::px4
