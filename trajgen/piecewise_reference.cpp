#include "trajgen/piecewise_reference.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

AxisPiece AxisPiece::constant(double value) {
  AxisPiece p;
  p.kind = Kind::Constant;
  p.c0 = value;
  return p;
}

AxisPiece AxisPiece::linear(double c0, double c1) {
  AxisPiece p;
  p.kind = Kind::Linear;
  p.c0 = c0;
  p.c1 = c1;
  return p;
}

AxisPiece AxisPiece::cosine(double amplitude, double omega) {
  AxisPiece p;
  p.kind = Kind::Cosine;
  p.amplitude = amplitude;
  p.omega = omega;
  return p;
}

AxisPiece AxisPiece::sine(double amplitude, double omega) {
  AxisPiece p;
  p.kind = Kind::Sine;
  p.amplitude = amplitude;
  p.omega = omega;
  return p;
}

AxisPiece AxisPiece::from_quintic(const QuinticSegment& q) {
  AxisPiece p;
  p.kind = Kind::Quintic;
  p.quintic = q;
  return p;
}

AxisSample AxisPiece::eval(double t) const noexcept {
  switch (kind) {
    case Kind::Constant:
      return {c0, 0.0, 0.0, 0.0};
    case Kind::Linear:
      return {c0 + c1 * t, c1, 0.0, 0.0};
    case Kind::Cosine: {
      const double c = std::cos(omega * t), s = std::sin(omega * t);
      const double w = omega, A = amplitude;
      return {A * c, -A * w * s, -A * w * w * c, A * w * w * w * s};
    }
    case Kind::Sine: {
      const double c = std::cos(omega * t), s = std::sin(omega * t);
      const double w = omega, A = amplitude;
      return {A * s, A * w * c, -A * w * w * s, -A * w * w * w * c};
    }
    case Kind::Quintic:
      return quintic.eval(t);
  }
  return {};
}

PiecewiseReference::PiecewiseReference(std::vector<ReferenceSegment> segments)
    : segments_(std::move(segments)) {
  if (segments_.empty()) throw std::invalid_argument("piecewise reference: no segments");
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const ReferenceSegment& s = segments_[k];
    std::ostringstream os;
    if (!(std::isfinite(s.t_start) && std::isfinite(s.t_end) && s.t_end > s.t_start)) {
      os << "piecewise reference: segments[" << k << "] = (" << s.t_start << ", " << s.t_end
         << "]: needs finite times with t_end > t_start";
      throw std::invalid_argument(os.str());
    }
    if (k > 0 && s.t_start != segments_[k - 1].t_end) {
      os << "piecewise reference: segments[" << k << "].t_start = " << s.t_start
         << ": must equal segments[" << k - 1 << "].t_end = " << segments_[k - 1].t_end;
      throw std::invalid_argument(os.str());
    }
  }
}

double PiecewiseReference::start_time() const noexcept {
  return segments_.empty() ? 0.0 : segments_.front().t_start;
}

double PiecewiseReference::end_time() const noexcept {
  return segments_.empty() ? 0.0 : segments_.back().t_end;
}

std::size_t PiecewiseReference::segment_index(double t) const noexcept {
  // First segment whose t_end >= t: the right-closed convention.
  const auto it = std::lower_bound(
      segments_.begin(), segments_.end(), t,
      [](const ReferenceSegment& s, double value) { return s.t_end < value; });
  if (it == segments_.end()) return segments_.empty() ? 0 : segments_.size() - 1;
  return static_cast<std::size_t>(it - segments_.begin());
}

Reference PiecewiseReference::at(double t) const noexcept {
  Reference ref;
  if (segments_.empty()) return ref;
  // Outside the defined span: hold the end value, at rest (also catches NaN times).
  bool hold = false;
  if (!(t >= start_time())) {
    t = start_time();
    hold = true;
  } else if (t > end_time()) {
    t = end_time();
    hold = true;
  }
  const ReferenceSegment& seg = segments_[segment_index(t)];
  const double local = t - seg.t_start;
  AxisSample s[4];
  for (int i = 0; i < 4; ++i) s[i] = seg.axes[static_cast<std::size_t>(i)].eval(local);
  ref.pos = Eigen::Vector3d(s[0].q, s[1].q, s[2].q);
  ref.psi = s[3].q;
  if (!hold) {
    ref.vel = Eigen::Vector3d(s[0].v, s[1].v, s[2].v);
    ref.acc = Eigen::Vector3d(s[0].a, s[1].a, s[2].a);
    ref.jerk = Eigen::Vector3d(s[0].j, s[1].j, s[2].j);
    ref.psi_dot = s[3].v;
    ref.psi_ddot = s[3].a;
    ref.psi_dddot = s[3].j;
  }
  return ref;
}

}  // namespace quadtune
