#pragma once
// A reference built from contiguous time segments, each giving every axis (x, y, z, psi) its
// own closed-form piece. Plans and the paper's tasks are both stored this way, so one
// evaluation routine (allocation-free, called at every solver stage) serves them all.
//
// Segment convention (docs/trajectories.md): segment k covers (t_start_k, t_end_k]; the first one is closed
// on both sides, [t_start_0, t_end_0]. A set point therefore holds up to and including the
// time at which it ends, and the next one starts just after.
// Outside [t_start_0, t_end_last] the reference holds its value at the nearer end with zero
// derivatives.
#include <array>
#include <optional>
#include <vector>

#include "trajgen/quintic.hpp"
#include "trajgen/quintic_block.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

/// What one axis does during one segment; `t` is local time, seconds since the segment start.
struct AxisPiece {
  enum class Kind {
    Constant,  ///< q = c0
    Linear,    ///< q = c0 + c1 t
    Cosine,    ///< q = amplitude cos(omega t)
    Sine,      ///< q = amplitude sin(omega t)
    Quintic,   ///< q = quintic.eval(t)
  };
  Kind kind = Kind::Constant;
  double c0 = 0.0;
  double c1 = 0.0;
  double amplitude = 0.0;
  double omega = 0.0;  ///< [rad/s]
  QuinticSegment quintic;

  static AxisPiece constant(double value);
  static AxisPiece linear(double c0, double c1);
  static AxisPiece cosine(double amplitude, double omega);
  static AxisPiece sine(double amplitude, double omega);
  static AxisPiece from_quintic(const QuinticSegment& q);

  [[nodiscard]] AxisSample eval(double t) const noexcept;
};

struct ReferenceSegment {
  double t_start = 0.0;  ///< [s]
  double t_end = 0.0;    ///< [s], > t_start
  std::array<AxisPiece, 4> axes;  ///< x, y, z, psi
};

class PiecewiseReference {
 public:
  PiecewiseReference() = default;

  /// Throws std::invalid_argument unless the segments are non-empty, each has
  /// t_end > t_start, and each starts where the previous one ended.
  explicit PiecewiseReference(std::vector<ReferenceSegment> segments);

  /// Allocation-free; O(log n) segment search.
  [[nodiscard]] Reference at(double t) const noexcept;

  [[nodiscard]] double start_time() const noexcept;
  [[nodiscard]] double end_time() const noexcept;
  [[nodiscard]] const std::vector<ReferenceSegment>& segments() const noexcept {
    return segments_;
  }

  /// Index of the segment that owns time t under the right-closed convention (clamped).
  [[nodiscard]] std::size_t segment_index(double t) const noexcept;

 private:
  std::vector<ReferenceSegment> segments_;
  // Per segment: its four axes as one block when all are quintics of one duration (the
  // fast path of at(), bit-identical to the axis-by-axis evaluation).
  std::vector<std::optional<QuinticBlock>> blocks_;
};

}  // namespace quadtune
