#include "trajgen/plan.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

namespace {
std::optional<std::string> check_finite(std::size_t k, const char* field,
                                        const Eigen::Vector4d& v) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << "waypoints[" << k << "]." << field << "[" << i << "] = " << v[i]
         << ": must be finite";
      return os.str();
    }
  }
  return std::nullopt;
}
}  // namespace

std::optional<std::string> PlanSpec::validate() const {
  if (waypoints.size() < 2) {
    std::ostringstream os;
    os << "waypoints: " << waypoints.size()
       << " given: a plan needs at least 2 (a start and an end)";
    return os.str();
  }
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    const Waypoint& w = waypoints[k];
    if (!std::isfinite(w.t)) {
      std::ostringstream os;
      os << "waypoints[" << k << "].t = " << w.t << ": must be finite";
      return os.str();
    }
    if (k > 0 && !(w.t > waypoints[k - 1].t)) {
      std::ostringstream os;
      os << "waypoints[" << k << "].t = " << w.t << ": must be greater than waypoints["
         << k - 1 << "].t = " << waypoints[k - 1].t;
      return os.str();
    }
    if (auto e = check_finite(k, "pos", w.pos)) return e;
    if (auto e = check_finite(k, "vel", w.vel)) return e;
    if (auto e = check_finite(k, "acc", w.acc)) return e;
  }
  return std::nullopt;
}

namespace {
PiecewiseReference build(const PlanSpec& spec) {
  if (auto err = spec.validate()) throw std::invalid_argument(*err);
  std::vector<ReferenceSegment> segments;
  segments.reserve(spec.waypoints.size() - 1);
  for (std::size_t k = 0; k + 1 < spec.waypoints.size(); ++k) {
    const Waypoint& a = spec.waypoints[k];
    const Waypoint& b = spec.waypoints[k + 1];
    ReferenceSegment seg;
    seg.t_start = a.t;
    seg.t_end = b.t;
    for (int i = 0; i < 4; ++i) {
      seg.axes[static_cast<std::size_t>(i)] = AxisPiece::from_quintic(
          QuinticSegment(b.t - a.t, AxisState{a.pos[i], a.vel[i], a.acc[i]},
                         AxisState{b.pos[i], b.vel[i], b.acc[i]}));
    }
    segments.push_back(seg);
  }
  return PiecewiseReference(std::move(segments));
}
}  // namespace

Plan::Plan(PlanSpec spec) : spec_(std::move(spec)), pieces_(build(spec_)) {}

}  // namespace quadtune
