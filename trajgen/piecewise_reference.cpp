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
  blocks_.reserve(segments_.size());
  for (const ReferenceSegment& s : segments_) {
    bool all_quintic = true;
    for (const AxisPiece& p : s.axes) all_quintic = all_quintic && p.kind == AxisPiece::Kind::Quintic;
    blocks_.push_back(all_quintic ? QuinticBlock::from({&s.axes[0].quintic, &s.axes[1].quintic,
                                                        &s.axes[2].quintic, &s.axes[3].quintic})
                                  : std::nullopt);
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
  // The four axes together when the segment is a quintic block, else one by one.
  const std::optional<QuinticBlock>& block = blocks_[static_cast<std::size_t>(seg - segments_.data())];
  AxisSamples4 b;
  if (!(block && block->eval(local, b))) {
    for (std::size_t i = 0; i < 4; ++i) {
      const AxisSample a = eval_piece(seg->axes[i], local);
      b.q[i] = a.q;
      b.v[i] = a.v;
      b.a[i] = a.a;
      b.j[i] = a.j;
    }
  }
  Reference ref;
  ref.pos = Eigen::Vector3d(b.q[0], b.q[1], b.q[2]);
  ref.psi = b.q[3];
  if (!hold) {
    ref.vel = Eigen::Vector3d(b.v[0], b.v[1], b.v[2]);
    ref.acc = Eigen::Vector3d(b.a[0], b.a[1], b.a[2]);
    ref.jerk = Eigen::Vector3d(b.j[0], b.j[1], b.j[2]);
    ref.psi_dot = b.v[3];
    ref.psi_ddot = b.a[3];
    ref.psi_dddot = b.j[3];
  }
  return ref;
}

}  // namespace quadtune
