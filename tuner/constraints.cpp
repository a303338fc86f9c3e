#include "tuner/constraints.hpp"

#include <algorithm>
#include <cmath>

#include "core/controllers/gain_vector.hpp"

namespace quadtune {

std::optional<std::string> ConstraintOptions::validate() const {
  if (auto e = theorem1_options.validate()) return "constraints." + *e;
  if (max_infeasible_fraction && !(*max_infeasible_fraction >= 0.0 && *max_infeasible_fraction < 1.0))
    return "constraints.max_infeasible_fraction = " + format_number(*max_infeasible_fraction) +
           ": must lie in [0, 1)";
  if (max_peak_current && !(*max_peak_current > 0.0 && std::isfinite(*max_peak_current)))
    return "constraints.max_peak_current = " + format_number(*max_peak_current) +
           ": must be a finite number > 0 [A]";
  if (max_tilt && !(*max_tilt > 0.0 && *max_tilt < 1.5707963267948966))
    return "constraints.max_tilt = " + format_number(*max_tilt) + ": must lie in (0, pi/2) rad";
  return std::nullopt;
}

std::optional<std::string> ValidationOptions::validate() const {
  if (runs < 0) return "validation.runs = " + std::to_string(runs) + ": must be >= 0 (0 = none)";
  return std::nullopt;
}

double theorem1_violation(const PcGains& gains, std::span<const double> masses,
                          const Theorem1Options& options) {
  double v = 0.0;
  for (double m : masses) {
    for (const Theorem1Condition& c : check_theorem1(gains, m, options)) {
      if (c.met) continue;
      v += std::isfinite(c.rhs) ? (c.rhs - c.lhs) / std::max(std::abs(c.rhs), 1.0) : 1000.0;
    }
  }
  return v;
}

double run_excess(const ConstraintOptions& c, const RunMeasures& m) {
  auto excess = [](double value, double limit) {
    return value > limit ? (value - limit) / std::max(limit, 1e-12) : 0.0;
  };
  double e = 0.0;
  // An infeasible-fraction limit of 0 has no relative scale: count the fraction itself.
  if (c.max_infeasible_fraction)
    e += *c.max_infeasible_fraction > 0.0 ? excess(m.infeasible_fraction, *c.max_infeasible_fraction)
                                          : m.infeasible_fraction;
  if (c.max_peak_current) e += excess(m.peak_current, *c.max_peak_current);
  if (c.max_tilt) e += excess(m.peak_tilt, *c.max_tilt);
  return e;
}

}  // namespace quadtune
