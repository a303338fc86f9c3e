#include "core/sim_setup.hpp"

#include <cmath>

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

namespace {
std::string bad(const char* field, double v, const char* want) {
  return std::string("simulation.") + field + " = " + format_number(v) + ": " + want;
}
}  // namespace

std::optional<std::string> SimSetup::validate() const {
  if (!reference) return "simulation: no reference";
  if (auto e = nominal.validate()) return e;
  if (auto e = controller.validate()) return e;
  if (auto e = cost.validate()) return e;
  if (!(step > 0.0) || !(step <= 0.1)) return bad("step", step, "must lie in (0, 0.1] s");
  if (method == IntegratorMethod::DP45 && (!(dp45_rtol > 0.0) || !std::isfinite(dp45_rtol)))
    return bad("dp45_rtol", dp45_rtol, "must be a finite number > 0");
  if (method == IntegratorMethod::DP45 && (!(dp45_atol > 0.0) || !std::isfinite(dp45_atol)))
    return bad("dp45_atol", dp45_atol, "must be a finite number > 0");
  if (!(sensor_period > 0.0) || !std::isfinite(sensor_period))
    return bad("sensor_period", sensor_period, "must be a finite number > 0 [s]");
  if (terms.turbulence && !terms.drag)
    return "simulation.turbulence: the gusts act through the drag model, which is off";
  return divergence.validate();
}

long SimSetup::delay_steps(const PlantSample& sample) const {
  return std::lround(sample.measurement_delay / step);
}

std::optional<std::string> SimSetup::validate_sample(const PlantSample& p) const {
  if (auto e = p.validate()) return e;
  if (terms.rotor_lag && !(p.rotor_time_constant >= step))
    return "sample.rotor_time_constant = " + format_number(p.rotor_time_constant) +
           ": must be >= the step (" + format_number(step) +
           " s) when the rotor lag is on; a faster lag is a stiff state the fixed-step "
           "integrators cannot follow (docs/model.md#rotor-lag)";
  if (terms.rotor_lag && terms.rotor_lag_state == RotorLagState::Speed &&
      !(p.rotor_time_constant_slowing() >= step))
    return "sample.rotor_time_constant_down = " + format_number(p.rotor_time_constant_slowing()) +
           ": must be >= the step (" + format_number(step) +
           " s) when the rotor lag is on; a faster lag is a stiff state the fixed-step "
           "integrators cannot follow (docs/model.md#rotor-lag)";
  if (terms.turbulence)
    if (auto e = p.turbulence_options(step).validate()) return e;
  return std::nullopt;
}

std::optional<std::string> DivergenceOptions::validate() const {
  if (!(max_tilt > 0.0) || !(max_tilt < 1.5707963267948966))
    return bad("max_tilt", max_tilt, "must lie in (0, pi/2) rad");
  if (!(max_position_error > 0.0)) return bad("max_position_error", max_position_error, "must be > 0 m");
  if (!(penalty > 0.0) || !std::isfinite(penalty))
    return bad("divergence_penalty", penalty, "must be a finite number > 0");
  return std::nullopt;
}

double divergence_penalty(const DivergenceOptions& o, double t_div, double Ts) {
  return o.penalty * (2.0 - t_div / Ts);
}

}  // namespace quadtune
