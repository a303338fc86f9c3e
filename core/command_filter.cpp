#include "core/command_filter.hpp"

#include <algorithm>

namespace quadtune {

TiltLimited limit_tilt(const Vec2& att_raw, const ControllerOptions& options) {
  TiltLimited out;
  out.att_cmd = att_raw;
  if (!options.tilt_limit) return out;
  for (int i = 0; i < 2; ++i) {
    const double a = std::clamp(att_raw[i], -options.tilt_max, options.tilt_max);
    if (a != att_raw[i]) out.active = true;
    out.att_cmd[i] = a;
  }
  return out;
}

Vec2 command_filter_acceleration(const Vec2& att_cmd, const Vec2& att_d, const Vec2& att_d_dot,
                                 double wn) {
  return wn * wn * (att_cmd - att_d) - 2.0 * wn * att_d_dot;
}

DesiredAttitude desired_attitude(const ControllerState& s, const Vec2& att_d_ddot,
                                 const Reference& ref) {
  DesiredAttitude d;
  d.eta << s.att_d[0], s.att_d[1], ref.psi;
  d.eta_dot << s.att_d_dot[0], s.att_d_dot[1], ref.psi_dot;
  d.eta_ddot << att_d_ddot[0], att_d_ddot[1], ref.psi_ddot;
  return d;
}

}  // namespace quadtune
