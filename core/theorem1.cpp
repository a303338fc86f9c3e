#include "core/theorem1.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/controllers/gain_vector.hpp"
#include "core/format.hpp"

namespace quadtune {

std::optional<std::string> Theorem1Options::validate() const {
  const struct { const char* name; double v; } fields[] = {
      {"epsilon1", epsilon1}, {"epsilon2", epsilon2}, {"epsilon3", epsilon3}};
  for (const auto& f : fields)
    if (!(std::isfinite(f.v) && f.v > 0.0))
      return std::string("theorem1.") + f.name + " = " + format_number(f.v) +
             ": must be a finite number > 0";
  return std::nullopt;
}

std::vector<Theorem1Condition> check_theorem1(const PcGains& gains, double mass,
                                              const Theorem1Options& options) {
  throw_if_invalid(options.validate());
  if (!(std::isfinite(mass) && mass > 0.0))
    throw std::invalid_argument("theorem1: mass = " + format_number(mass) +
                                ": must be a finite number > 0");
  const double m = mass, e1 = options.epsilon1, e2 = options.epsilon2, e3 = options.epsilon3;
  const double kp_min = gains.kp.minCoeff();
  const double kd_min = gains.kd.minCoeff(), kd_max = gains.kd.maxCoeff();
  const double ki_min = gains.ki.minCoeff(), ki_max = gains.ki.maxCoeff();

  std::vector<Theorem1Condition> out;
  out.reserve(3);

  Theorem1Condition c41;
  c41.id = "41";
  c41.formula =
      "min(Kp) > max{m (e1 + e2^2) - e2 min(Kd), (e1 max(Kd) + max(Ki)) / e2, "
      "m e1 - e2 min(Ki) / e1}";
  c41.lhs = kp_min;
  c41.rhs = std::max({m * (e1 + e2 * e2) - e2 * kd_min, (e1 * kd_max + ki_max) / e2,
                      m * e1 - e2 * ki_min / e1});
  out.push_back(c41);

  Theorem1Condition c42;
  c42.id = "42";
  c42.formula =
      "min(Kd) > max{m e1 / e2 - min(Kp) / e2 + n_num / n_den + m e2, m e2}, "
      "n_num = (e1 max(Kd) + max(Ki) + m e1 e2)^2, "
      "n_den = e2 (e1 min(Kp) + e2 min(Ki) - m e1^2) > 0";
  c42.lhs = kd_min;
  const double n_num = std::pow(e1 * kd_max + ki_max + m * e1 * e2, 2);
  const double n_den = e2 * (e1 * kp_min + e2 * ki_min - m * e1 * e1);
  c42.rhs = n_den > 0.0
                ? std::max(m * e1 / e2 - kp_min / e2 + n_num / n_den + m * e2, m * e2)
                : std::numeric_limits<double>::infinity();
  out.push_back(c42);

  Theorem1Condition c43;
  c43.id = "43";
  c43.formula = "min(K) > e3 / (4 min(Lambda))";
  c43.lhs = gains.k.minCoeff();
  c43.rhs = e3 / (4.0 * gains.lambda.minCoeff());
  out.push_back(c43);

  for (Theorem1Condition& c : out) c.met = c.lhs > c.rhs;
  return out;
}

bool theorem1_met(const std::vector<Theorem1Condition>& conditions) {
  return std::all_of(conditions.begin(), conditions.end(),
                     [](const Theorem1Condition& c) { return c.met; });
}

}  // namespace quadtune
