#include "core/motor.hpp"

#include <cmath>

namespace quadtune {

double hover_electrical_power(const QuadParams& p) {
  const double w_sq = p.m * p.g / (4.0 * p.b);
  const Vec4 w_sq4 = Vec4::Constant(w_sq);
  const Vec4 w4 = Vec4::Constant(std::sqrt(w_sq));
  return electrical_power(p, motor_currents(p, w4, w_sq4));
}

}  // namespace quadtune
