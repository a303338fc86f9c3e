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

namespace {

// Shared by AxisPiece::eval and PiecewiseReference::at, so the per-stage reference inlines it.
inline AxisSample eval_piece(const AxisPiece& p, double t) noexcept {
  using Kind = AxisPiece::Kind;
  switch (p.kind) {
    case Kind::Constant:
      return {p.c0, 0.0, 0.0, 0.0};
    case Kind::Linear:
      return {p.c0 + p.c1 * t, p.c1, 0.0, 0.0};
    case Kind::Cosine: {
      const double c = std::cos(p.omega * t), s = std::sin(p.omega * t);
      const double w = p.omega, A = p.amplitude;
      return {A * c, -A * w * s, -A * w * w * c, A * w * w * w * s};
    }
    case Kind::Sine: {
      const double c = std::cos(p.omega * t), s = std::sin(p.omega * t);
      const double w = p.omega, A = p.amplitude;
      return {A * s, A * w * c, -A * w * w * s, -A * w * w * w * c};
    }
    case Kind::Quintic:
      return p.quintic.eval(t);
  }
  return {};
}

}  // namespace

AxisSample AxisPiece::eval(double t) const noexcept { return eval_piece(*this, t); }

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
  if (segments_.empty()) return Reference{};
  // Outside the defined span: hold the end value, at rest (also catches NaN times).
  bool hold = false;
  if (!(t >= segments_.front().t_start)) {
    t = segments_.front().t_start;
    hold = true;
  } else if (t > segments_.back().t_end) {
    t = segments_.back().t_end;
    hold = true;
  }
  // First segment whose t_end >= t (right-closed), by a forward scan: tasks have a handful
  // of segments, and this runs at every solver stage.
  const ReferenceSegment* seg = segments_.data();
  const ReferenceSegment* last = seg + (segments_.size() - 1);
  while (seg != last && seg->t_end < t) ++seg;
  const double local = t - seg->t_start;
  const AxisSample x = eval_piece(seg->axes[0], local), y = eval_piece(seg->axes[1], local),
                   z = eval_piece(seg->axes[2], local), psi = eval_piece(seg->axes[3], local);
  Reference ref;
  ref.pos = Eigen::Vector3d(x.q, y.q, z.q);
  ref.psi = psi.q;
  if (!hold) {
    ref.vel = Eigen::Vector3d(x.v, y.v, z.v);
    ref.acc = Eigen::Vector3d(x.a, y.a, z.a);
    ref.jerk = Eigen::Vector3d(x.j, y.j, z.j);
    ref.psi_dot = psi.v;
    ref.psi_ddot = psi.a;
    ref.psi_dddot = psi.j;
  }
  return ref;
}

}  // namespace quadtune
