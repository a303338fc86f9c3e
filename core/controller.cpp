#include "core/controller.hpp"

#include <cmath>

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

std::optional<std::string> ControllerOptions::validate() const {
  auto bad = [](const char* name, double v, const char* want) {
    return std::string("controller.") + name + " = " + format_number(v) + ": " + want;
  };
  if (!(std::isfinite(filter_wn) && filter_wn > 0.0))
    return bad("filter_wn", filter_wn, "must be a finite number > 0 [rad/s]");
  if (!(std::isfinite(thrust_floor_factor) && thrust_floor_factor >= 0.0 &&
        thrust_floor_factor < 1.0))
    return bad("thrust_floor_factor", thrust_floor_factor,
               "must be in [0, 1) (a fraction of the hover thrust)");
  // Beyond pi/2 the angle formulas would command an upside-down vehicle.
  if (!(std::isfinite(tilt_max) && tilt_max > 0.0 && tilt_max < kPi / 2.0))
    return bad("tilt_max", tilt_max, "must be in (0, pi/2) [rad]");
  if (!(std::isfinite(sign_boundary) && sign_boundary >= 0.0))
    return bad("sign_boundary", sign_boundary,
               "must be a finite number >= 0 (0 = true sign function)");
  return std::nullopt;
}

}  // namespace quadtune
