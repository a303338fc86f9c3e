#include "core/controller.hpp"

#include "core/schema.hpp"

namespace quadtune {

const schema::Schema<ControllerOptions>& controller_options_schema() {
  using namespace schema;
  using O = ControllerOptions;
  static const Schema<O> s{
      "controller.options",
      {
          number("filter_wn", &O::filter_wn, positive(), "rad/s", "command-filter natural frequency"),
          boolean("thrust_floor", &O::thrust_floor, "clamp the vertical command at f_min"),
          number("thrust_floor_factor", &O::thrust_floor_factor,
                 in_range({0.0, true}, {1.0, false}, "(a fraction of the hover thrust)"), "",
                 "f_min = factor m^ g"),
          boolean("tilt_limit", &O::tilt_limit, "limit the commanded roll and pitch to plus or minus tilt_max"),
          // Beyond pi/2 the angle formulas would command an upside-down vehicle.
          number("tilt_max", &O::tilt_max, in_range({0.0, false}, {kPi / 2.0, false, "pi/2"}), "rad",
                 "the tilt limit"),
          number("sign_boundary", &O::sign_boundary, non_negative("(0 = true sign function)"), "",
                 "SC: boundary-layer width of sign()"),
      },
      {}};
  return s;
}

std::optional<std::string> ControllerOptions::validate() const {
  return controller_options_schema().validate(*this);
}

}  // namespace quadtune
