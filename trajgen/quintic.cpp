#include "trajgen/quintic.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadtune {

namespace {
std::array<double, 6> normalised_coefficients(double T, const AxisState& start,
                                              const AxisState& end) {
  const double h = end.q - start.q;
  const double V0 = start.v * T, A0 = start.a * T * T;
  const double V1 = end.v * T, A1 = end.a * T * T;
  return {start.q,
          V0,
          0.5 * A0,
          10.0 * h - 6.0 * V0 - 4.0 * V1 - 0.5 * (3.0 * A0 - A1),
          -15.0 * h + 8.0 * V0 + 7.0 * V1 + 0.5 * (3.0 * A0 - 2.0 * A1),
          6.0 * h - 3.0 * V0 - 3.0 * V1 - 0.5 * (A0 - A1)};
}

// q, dq/dx, d2q/dx2, d3q/dx3 of sum c_k x^k, by Horner.
AxisSample horner(const std::array<double, 6>& c, double x) {
  AxisSample out;
  out.q = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
  out.v = c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])));
  out.a = 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
  out.j = 6.0 * c[3] + x * (24.0 * c[4] + x * 60.0 * c[5]);
  return out;
}
}  // namespace

QuinticSegment::QuinticSegment(double T, const AxisState& start, const AxisState& end) : T_(T) {
  if (!(std::isfinite(T) && T > 0.0)) {
    std::ostringstream os;
    os << "quintic segment: T = " << T << ": must be finite and > 0";
    throw std::invalid_argument(os.str());
  }
  const double values[] = {start.q, start.v, start.a, end.q, end.v, end.a};
  const char* names[] = {"start.q", "start.v", "start.a", "end.q", "end.v", "end.a"};
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream os;
      os << "quintic segment: " << names[i] << " = " << values[i] << ": must be finite";
      throw std::invalid_argument(os.str());
    }
  }
  inv_T_ = 1.0 / T;
  b_ = normalised_coefficients(T, start, end);
  // The same polynomial expanded about the end, in u = 1 - tau: the move run backwards.
  e_ = normalised_coefficients(T, AxisState{end.q, -end.v, end.a},
                               AxisState{start.q, -start.v, start.a});
}

AxisSample QuinticSegment::eval(double t) const noexcept {
  if (t < 0.0) return {b_[0], 0.0, 0.0, 0.0};
  if (t > T_) return {e_[0], 0.0, 0.0, 0.0};
  const double inv = inv_T_;
  const double s = t * inv;
  // Expand about the nearer end: the end conditions then come out exactly, and the
  // cancellation among the b_k (large when T is short) never reaches the ends.
  AxisSample out;
  double sign = 1.0;
  if (s <= 0.5) {
    out = horner(b_, s);
  } else {
    out = horner(e_, 1.0 - s);
    sign = -1.0;  // d/dtau = -d/du
  }
  out.v *= sign * inv;
  out.a *= inv * inv;
  out.j *= sign * inv * inv * inv;
  return out;
}

std::array<double, 6> QuinticSegment::coefficients() const noexcept {
  std::array<double, 6> c{};
  double scale = 1.0;
  for (int k = 0; k < 6; ++k) {
    c[k] = b_[k] / scale;
    scale *= T_;
  }
  return c;
}

}  // namespace quadtune
