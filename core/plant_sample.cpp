#include "core/plant_sample.hpp"

#include <cmath>

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {
std::string bad(const char* field, double v, const char* want) {
  return std::string("sample.") + field + " = " + format_number(v) + ": " + want;
}
}  // namespace

std::optional<std::string> PlantSample::validate() const {
  if (auto e = truth.validate()) return e;
  if (!wind_I.allFinite()) return "sample.wind: must be finite";
  if (!(noise_variance >= 0.0) || !std::isfinite(noise_variance))
    return bad("noise_variance", noise_variance, "must be a finite number >= 0");
  if (!(rotor_time_constant >= 0.0) || !std::isfinite(rotor_time_constant))
    return bad("rotor_time_constant", rotor_time_constant, "must be a finite number >= 0 [s]");
  if (!(rotor_time_constant_down >= 0.0) || !std::isfinite(rotor_time_constant_down))
    return bad("rotor_time_constant_down", rotor_time_constant_down, "must be a finite number >= 0 [s]");
  if (!(measurement_delay >= 0.0) || !(measurement_delay <= kMaxMeasurementDelay))
    return bad("measurement_delay", measurement_delay, "must lie in [0, 0.1] s");
  if (!(turbulence_w20 >= 0.0) || !std::isfinite(turbulence_w20))
    return bad("turbulence_w20", turbulence_w20, "must be a finite number >= 0 [m/s]");
  if (!initial_position_offset.allFinite())
    return "sample.initial_position_offset: must be finite";
  if (!initial_attitude_offset.allFinite())
    return "sample.initial_attitude_offset: must be finite";
  // W(eta) is singular at |phi| = pi/2; |theta| = pi/2 is gimbal lock for this sequence too.
  for (int i = 0; i < 2; ++i)
    if (!(std::abs(initial_attitude_offset[i]) < 1.5707963267948966))
      return bad(i == 0 ? "initial_attitude_offset[0] (roll)" : "initial_attitude_offset[1] (pitch)",
                 initial_attitude_offset[i], "must lie in (-pi/2, pi/2) rad");
  return std::nullopt;
}

DrydenOptions PlantSample::turbulence_options(double dt) const {
  DrydenOptions o;
  o.key = "turbulence";  // short enough to stay in the string's own buffer (no allocation)
  o.w20 = turbulence_w20;
  o.seed = turbulence_seed;
  o.dt = dt;
  o.airspeed = wind_I.norm();
  // The u component lies along the mean wind; a calm or vertical wind keeps heading +x.
  if (wind_I[0] != 0.0 || wind_I[1] != 0.0) o.heading = std::atan2(wind_I[1], wind_I[0]);
  return o;
}

}  // namespace quadtune
