#include "core/px4/tasks.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/enum_table.hpp"

namespace quadtune::px4 {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const EnumTable<Task>& task_table() {
  static const EnumTable<Task> t{{
      {Task::hover, "px4-hover", "recover from 0.5 m off and 10 deg of yaw to a hover at 2 m"},
      {Task::step, "px4-step", "a 1 m step north at t = 1 s, hovering at 2 m"},
      {Task::p2p, "px4-p2p", "a quintic move to (1, 1, -1) NED over 10 s, then hold"},
      {Task::helix, "px4-helix", "a climbing helix of radius 1 m, 0.2 rev/s after a 2 s ramp"},
  }};
  return t;
}

/// The minimum-jerk blend sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its first two
/// derivatives in tau, held at 0 before tau = 0 and at 1 after tau = 1.
struct Blend {
  double s = 0.0, ds = 0.0, dds = 0.0;
};

Blend quintic(double tau) {
  if (tau <= 0.0) return {};
  if (tau >= 1.0) return {1.0, 0.0, 0.0};
  const double t2 = tau * tau;
  return {t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau)), t2 * (30.0 + tau * (-60.0 + 30.0 * tau)),
          tau * (60.0 + tau * (-180.0 + 120.0 * tau))};
}

/// S(tau), the integral of sigma from 0: 2.5 tau^4 - 3 tau^5 + tau^6 up to tau = 1, then
/// 0.5 + (tau - 1), so that the helix angle is Omega_H T_r S(t / T_r).
double quintic_integral(double tau) {
  if (tau <= 0.0) return 0.0;
  if (tau >= 1.0) return 0.5 + (tau - 1.0);
  const double t4 = tau * tau * tau * tau;
  return t4 * (2.5 + tau * (-3.0 + tau));
}

// px4-p2p: ENU (0, 0, 0) to ENU (1, 1, 1) = NED (1, 1, -1) over 10 s.
const Eigen::Vector3d kP2pGoal{1.0, 1.0, -1.0};  // NED [m]
constexpr double kP2pDuration = 10.0;            // [s]

// px4-helix, in ENU: radius, final angular rate, climb per radian, ramp.
constexpr double kHelixRadius = 1.0;                                 // [m]
constexpr double kHelixRate = 2.0 * std::numbers::pi * 0.2;          // Omega_H [rad/s]
constexpr double kHelixClimb = 0.5 / (2.0 * std::numbers::pi);       // c [m/rad]
constexpr double kHelixRamp = 2.0;                                   // T_r [s]

const Eigen::Vector3d kHoverAltitude{0.0, 0.0, -2.0};  // NED [m]
constexpr double kStepTime = 1.0;                      // [s]

Setpoint position_only(const Eigen::Vector3d& p) {
  // PX4 treats NaN feed-forwards as absent: the position loop alone flies hover and step.
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(kNaN);
  return {p, none, none, 0.0, kNaN};
}

Setpoint p2p_setpoint(double t) {
  const Blend b = quintic(t / kP2pDuration);
  return {kP2pGoal * b.s, kP2pGoal * (b.ds / kP2pDuration),
          kP2pGoal * (b.dds / (kP2pDuration * kP2pDuration)), 0.0, 0.0};
}

Setpoint helix_setpoint(double t) {
  const double tau = t / kHelixRamp;
  const Blend b = quintic(tau);
  const double th = kHelixRate * kHelixRamp * quintic_integral(tau);
  const double dth = kHelixRate * b.s;
  const double ddth = kHelixRate * b.ds / kHelixRamp;
  const double c = std::cos(th), s = std::sin(th);
  const double R = kHelixRadius;
  // ENU east, north, up and their time derivatives.
  const double e = R * (c - 1.0), de = -R * s * dth, dde = -R * (c * dth * dth + s * ddth);
  const double n = R * s, dn = R * c * dth, ddn = R * (c * ddth - s * dth * dth);
  const double u = kHelixClimb * th, du = kHelixClimb * dth, ddu = kHelixClimb * ddth;
  // NED = (north, east, -up).
  return {{n, e, -u}, {dn, de, -du}, {ddn, dde, -ddu}, 0.0, 0.0};
}

}  // namespace

std::string_view task_name(Task task) { return task_table().name(task); }

std::optional<Task> parse_task(std::string_view name) { return task_table().parse(name); }

const std::vector<Task>& all_tasks() {
  static const std::vector<Task> tasks{Task::hover, Task::step, Task::p2p, Task::helix};
  return tasks;
}

double default_duration(Task task) {
  switch (task) {
    case Task::hover: return 10.0;
    case Task::step: return 6.0;
    case Task::p2p: return 15.0;
    case Task::helix: return 15.0;
  }
  return 0.0;
}

TaskStart task_start(Task task) {
  switch (task) {
    case Task::hover: return {{0.5, 0.0, -2.0}, 10.0 * std::numbers::pi / 180.0};
    case Task::step: return {kHoverAltitude, 0.0};
    case Task::p2p:
    case Task::helix: return {Eigen::Vector3d::Zero(), 0.0};
  }
  return {Eigen::Vector3d::Zero(), 0.0};
}

Setpoint task_setpoint(Task task, double t) {
  switch (task) {
    case Task::hover: return position_only(kHoverAltitude);
    case Task::step:
      return position_only(t < kStepTime ? kHoverAltitude : Eigen::Vector3d{1.0, 0.0, -2.0});
    case Task::p2p: return p2p_setpoint(t);
    case Task::helix: return helix_setpoint(t);
  }
  return position_only(kHoverAltitude);
}

Eigen::Vector3d task_reference(Task task, double t) { return task_setpoint(task, t).position; }

}  // namespace quadtune::px4
