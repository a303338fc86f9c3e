#pragma once
// The paper's reference tasks (docs/trajectories.md, eqs. 52-53) and job-file waypoint tasks, behind one
// type the simulation samples.
//
// p2p, Ts = 25 s, set points [x, y, z, psi] on right-closed segments (docs/trajectories.md):
//   [1, 1, 1,  pi/10] on [0, 5]     [0, 1, 1,  pi/10] on (5, 10]   [0, 0, 1, -pi/10] on (10, 15]
//   [1, 0, 1, -pi/10] on (15, 20]   [1, 0, 0,  0    ] on (20, 25]
//   NT: the set points as steps. T: per axis a rest-to-rest quintic spanning each segment, from
//   the previous set point (the start state, origin and psi = 0, for the first) to the
//   segment's set point, reached exactly at the segment's end.
//
// helix, Ts = 30 s, k1 = 0.4 m, k2 = 0.3 (1/s), k3 = 30 s/m, w = k2 pi:
//   [k1 cos(w t), k1 sin(w t), t / k3, pi/10] on [0, 8 pi]  (analytic, derivatives too, NT and T)
//   [0, 0, 8 pi / k3, pi/10] on (8 pi, 27]    [0, 0, 0, -pi/10] on (27, 30]
//   NT: hover point and landing point as steps (x, y jump at t = 8 pi, z at t = 27).
//   T: a quintic from the helix end to the hover point spanning (8 pi, 27] and one from the
//   hover point to the origin spanning (27, 30], zero velocity and acceleration at both ends
//   (with velocity_continuous_join the first starts with the helix's end velocity and
//   acceleration instead).
//
// Yaw: NT always uses the task's steps (it is the raw reference). In T, `Shaped` shapes psi
// with quintics like the positions (helix: 0 -> pi/10 over [0, 8 pi], pi/10 -> -pi/10 over
// (27, 30]); `Steps` keeps the task's psi steps. Under steps the value at t = 0 belongs to the
// first segment, so psi_d(0) = pi/10 although the vehicle starts at psi = 0 (the jump is at
// t = 0: the paper's reference "jumps at t = 0", docs/trajectories.md).
#include <optional>
#include <string>
#include <string_view>

#include "trajgen/piecewise_reference.hpp"
#include "trajgen/plan.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

enum class TaskKind { P2P, Helix };
enum class TrajMode { NT, T };
enum class YawMode { Shaped, Steps };

/// Names are "p2p" / "helix", "NT" / "T", "shaped" / "steps"; the enum tables of
/// core/enums.hpp parse them (ignoring case).
[[nodiscard]] std::string_view task_kind_name(TaskKind kind);
[[nodiscard]] std::string_view traj_mode_name(TrajMode mode);
[[nodiscard]] std::string_view yaw_mode_name(YawMode mode);

/// Helix constants of eq. 53.
inline constexpr double kHelixK1 = 0.4;   ///< radius [m]
inline constexpr double kHelixK2 = 0.3;   ///< angular rate / pi [1/s]
inline constexpr double kHelixK3 = 30.0;  ///< climb: z = t / k3 [s/m]

/// Task duration Ts [s]: 25 for p2p, 30 for helix.
[[nodiscard]] double task_duration(TaskKind kind) noexcept;

struct TaskOptions {
  TaskKind kind = TaskKind::P2P;
  TrajMode traj = TrajMode::T;
  YawMode yaw = YawMode::Shaped;  ///< used in T only; NT is always the raw steps
  /// helix in T only: the quintic leaving the helix starts with the helix's end velocity and
  /// acceleration (C^2 join) instead of at rest. No effect elsewhere (p2p and NT have no
  /// join to shape), so a job may set it for every scenario.
  bool velocity_continuous_join = false;

  /// e.g. "task.kind = 7: must be p2p or helix"; nullopt when valid.
  [[nodiscard]] std::optional<std::string> validate() const;
};

class TaskReference {
 public:
  /// One of the paper's tasks. Throws std::invalid_argument when options are invalid.
  explicit TaskReference(const TaskOptions& options);

  /// A job-file waypoint task: Ts is the plan's last waypoint time; before the first
  /// waypoint the reference holds it at rest.
  explicit TaskReference(const Plan& plan);

  /// Allocation-free; called at every solver stage. Past Ts (or before 0) the reference
  /// holds its end value with zero derivatives.
  [[nodiscard]] Reference at(double t) const noexcept { return pieces_.at(t); }

  /// Ts [s].
  [[nodiscard]] double duration() const noexcept { return duration_; }

  /// The paper-task options this reference was built from; nullopt for a plan.
  [[nodiscard]] const std::optional<TaskOptions>& options() const noexcept { return options_; }
  [[nodiscard]] const PiecewiseReference& pieces() const noexcept { return pieces_; }

 private:
  std::optional<TaskOptions> options_;
  PiecewiseReference pieces_;
  double duration_ = 0.0;
};

}  // namespace quadtune
