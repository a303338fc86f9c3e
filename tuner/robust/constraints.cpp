#include "tuner/robust/constraints.hpp"

#include <algorithm>
#include <cmath>

#include "core/controllers/gain_vector.hpp"
#include "core/schema.hpp"

namespace quadtune {

const schema::Schema<ConstraintOptions>& constraint_options_schema() {
  using namespace schema;
  using C = ConstraintOptions;
  auto epsilon = [](std::string_view key, double Theorem1Options::*m) {
    return number<C>(key, [m](C& c) -> double& { return c.theorem1_options.*m; }, positive(), "",
                     "Theorem 1's constant");
  };
  static const Schema<C> s{
      "constraints",
      {
          boolean("theorem1", &C::theorem1,
                  "PC only: enforce conditions (41)-(43) of the paper's Theorem 1 "
                  "([controllers](controllers.md)) at the nominal mass, at every drawn mass and at "
                  "both ends of the uncertainty set's mass range (a held-out draw may fall anywhere "
                  "in it). A violating candidate is not simulated; it costs `divergence_penalty x "
                  "(3 + v)`, v its summed relative violation, so it ranks above every feasible "
                  "candidate and the optimizer is led back"),
          boolean("theorem1_mass_range", &C::theorem1_mass_range,
                  "with `theorem1`: also check the two ends of the set's mass range; `false` checks "
                  "the nominal and the drawn masses only, as quadtune did before 2026-12-24 (the "
                  "study's TG-R jobs set it, so that the committed study repeats)"),
          epsilon("epsilon1", &Theorem1Options::epsilon1),
          epsilon("epsilon2", &Theorem1Options::epsilon2),
          epsilon("epsilon3", &Theorem1Options::epsilon3),
          optional_number("max_infeasible_fraction", &C::max_infeasible_fraction,
                          in_range({0.0, true}, {1.0, false}), "",
                          "per run: samples with a rotor speed outside [0, w_max] / samples"),
          optional_number("max_peak_current", &C::max_peak_current, positive(), "A",
                          "per run: peak motor current"),
          optional_number("max_tilt", &C::max_tilt, in_range({0.0, false}, {kPi / 2.0, false, "pi/2"}),
                          "rad", "per run: peak roll or pitch"),
      },
      {}};
  return s;
}

std::optional<std::string> ConstraintOptions::validate() const {
  return constraint_options_schema().validate(*this);
}

const schema::Schema<ValidationOptions>& validation_options_schema() {
  using namespace schema;
  using V = ValidationOptions;
  static const Schema<V> s{
      "validation",
      {
          integer("runs", &V::runs, at_least(0, "(0 = none)"),
                  "Monte-Carlo runs on held-out draws after tuning"),
          optional_integer("seed", &V::seed, at_least(0), "the uncertainty seed + 1",
                           "the held-out draws' seed"),
          number("max_infeasible_fraction", &V::max_infeasible_fraction,
                 in_range({0.0, true}, {1.0, true}, "(1 = off)"), "",
                 "a held-out run fails when more than this share of its samples needs a rotor "
                 "speed outside [0, w_max] (a motor current above i(w_max), docs/model.md, or "
                 "reverse thrust)"),
          optional_boolean<V>("theorem1", member(&V::theorem1), "`true` for pc",
                              "PC only: a held-out run fails when Theorem 1's conditions (41)-(43) "
                              "do not hold at its drawn true mass ([constraints]' epsilons)"),
      },
      {}};
  return s;
}

std::optional<std::string> ValidationOptions::validate() const {
  return validation_options_schema().validate(*this);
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
