#include "trajgen/task.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace quadtune {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct SetPoint {
  double x, y, z, psi;
  [[nodiscard]] double operator[](int i) const {
    return i == 0 ? x : i == 1 ? y : i == 2 ? z : psi;
  }
};

constexpr double kP2PSegment = 5.0;  // [s]
constexpr std::array<SetPoint, 5> kP2PSetPoints{{
    {1.0, 1.0, 1.0, kPi / 10.0},
    {0.0, 1.0, 1.0, kPi / 10.0},
    {0.0, 0.0, 1.0, -kPi / 10.0},
    {1.0, 0.0, 1.0, -kPi / 10.0},
    {1.0, 0.0, 0.0, 0.0},
}};
constexpr SetPoint kStartState{0.0, 0.0, 0.0, 0.0};

PiecewiseReference build_p2p(const TaskOptions& o) {
  std::vector<ReferenceSegment> segments;
  SetPoint prev = kStartState;
  for (std::size_t k = 0; k < kP2PSetPoints.size(); ++k) {
    const SetPoint& sp = kP2PSetPoints[k];
    ReferenceSegment seg;
    seg.t_start = kP2PSegment * static_cast<double>(k);
    seg.t_end = kP2PSegment * static_cast<double>(k + 1);
    for (int i = 0; i < 4; ++i) {
      const bool shape = o.traj == TrajMode::T && (i < 3 || o.yaw == YawMode::Shaped);
      seg.axes[static_cast<std::size_t>(i)] =
          shape ? AxisPiece::from_quintic(QuinticSegment::rest_to_rest(kP2PSegment, prev[i], sp[i]))
                : AxisPiece::constant(sp[i]);
    }
    segments.push_back(seg);
    prev = sp;
  }
  return PiecewiseReference(std::move(segments));
}

PiecewiseReference build_helix(const TaskOptions& o) {
  const double w = kHelixK2 * kPi;         // [rad/s]
  const double t_helix = 8.0 * kPi;        // end of the helix [s]
  const double t_land = 27.0;              // start of the descent [s]
  const double Ts = task_duration(TaskKind::Helix);
  const double z_hover = t_helix / kHelixK3;
  const double psi_up = kPi / 10.0, psi_down = -kPi / 10.0;
  const bool T = o.traj == TrajMode::T;
  const bool shape_yaw = T && o.yaw == YawMode::Shaped;

  ReferenceSegment helix;
  helix.t_start = 0.0;
  helix.t_end = t_helix;
  helix.axes[0] = AxisPiece::cosine(kHelixK1, w);
  helix.axes[1] = AxisPiece::sine(kHelixK1, w);
  helix.axes[2] = AxisPiece::linear(0.0, 1.0 / kHelixK3);
  helix.axes[3] = shape_yaw
                      ? AxisPiece::from_quintic(QuinticSegment::rest_to_rest(t_helix, 0.0, psi_up))
                      : AxisPiece::constant(psi_up);

  ReferenceSegment hover;
  hover.t_start = t_helix;
  hover.t_end = t_land;
  const std::array<double, 3> hover_pos{0.0, 0.0, z_hover};
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!T) {
      hover.axes[ui] = AxisPiece::constant(hover_pos[ui]);
      continue;
    }
    const AxisSample end = helix.axes[ui].eval(t_helix);
    const AxisState from = o.velocity_continuous_join ? AxisState{end.q, end.v, end.a}
                                                      : AxisState{end.q, 0.0, 0.0};
    hover.axes[ui] = AxisPiece::from_quintic(
        QuinticSegment(t_land - t_helix, from, AxisState{hover_pos[ui], 0.0, 0.0}));
  }
  hover.axes[3] = AxisPiece::constant(psi_up);

  ReferenceSegment descent;
  descent.t_start = t_land;
  descent.t_end = Ts;
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    descent.axes[ui] = T ? AxisPiece::from_quintic(
                               QuinticSegment::rest_to_rest(Ts - t_land, hover_pos[ui], 0.0))
                         : AxisPiece::constant(0.0);
  }
  descent.axes[3] =
      shape_yaw
          ? AxisPiece::from_quintic(QuinticSegment::rest_to_rest(Ts - t_land, psi_up, psi_down))
          : AxisPiece::constant(psi_down);

  return PiecewiseReference({helix, hover, descent});
}

PiecewiseReference build_task(const TaskOptions& o) {
  if (auto err = o.validate()) throw std::invalid_argument(*err);
  return o.kind == TaskKind::P2P ? build_p2p(o) : build_helix(o);
}

}  // namespace

std::string_view task_kind_name(TaskKind kind) {
  switch (kind) {
    case TaskKind::P2P: return "p2p";
    case TaskKind::Helix: return "helix";
  }
  return "?";
}

std::string_view traj_mode_name(TrajMode mode) {
  switch (mode) {
    case TrajMode::NT: return "NT";
    case TrajMode::T: return "T";
  }
  return "?";
}

std::string_view yaw_mode_name(YawMode mode) {
  switch (mode) {
    case YawMode::Shaped: return "shaped";
    case YawMode::Steps: return "steps";
  }
  return "?";
}

double task_duration(TaskKind kind) noexcept {
  return kind == TaskKind::Helix ? 30.0 : 25.0;
}

std::optional<std::string> TaskOptions::validate() const {
  // Enums read from files or casts can hold values outside the enumerators.
  auto bad = [](const char* field, int value, const char* want) {
    std::ostringstream os;
    os << "task." << field << " = " << value << ": must be " << want;
    return os.str();
  };
  if (kind != TaskKind::P2P && kind != TaskKind::Helix)
    return bad("kind", static_cast<int>(kind), "p2p or helix");
  if (traj != TrajMode::NT && traj != TrajMode::T)
    return bad("traj", static_cast<int>(traj), "NT or T");
  if (yaw != YawMode::Shaped && yaw != YawMode::Steps)
    return bad("yaw", static_cast<int>(yaw), "shaped or steps");
  return std::nullopt;
}

TaskReference::TaskReference(const TaskOptions& options)
    : options_(options), pieces_(build_task(options)), duration_(task_duration(options.kind)) {}

TaskReference::TaskReference(const Plan& plan)
    : pieces_(plan.pieces()), duration_(plan.end_time()) {
  if (!(duration_ > 0.0)) {
    std::ostringstream os;
    os << "waypoints[" << plan.spec().waypoints.size() - 1 << "].t = " << duration_
       << ": must be > 0 (a task runs from t = 0 to its last waypoint)";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace quadtune
