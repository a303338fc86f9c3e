#pragma once
// Constraints on a tuning ([constraints] in a job file, docs/jobs.md#constraints).
//
// - theorem1 (PC only): the sufficient conditions (41)-(43) of the paper's Theorem 1 at the
//   nominal mass and at every sampled true mass. A candidate that violates them is not
//   simulated: it costs penalty (3 + v), v the summed relative violation, so it ranks above
//   every feasible candidate (whose cost is at most the earliest divergence, 2 penalty) and an
//   optimizer is led back by the slope of v.
// - max_infeasible_fraction, max_peak_current, max_tilt: limits on each run. A completed run
//   beyond a limit costs penalty (1 + e / (1 + e)), e its summed relative excess: above every
//   run within the limits, and like a divergence.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/controllers/controller_kind.hpp"
#include "core/controllers/pc_controller.hpp"
#include "core/sim_setup.hpp"
#include "core/theorem1.hpp"

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

/// [constraints] in a job file (constraint_options_schema()).
struct ConstraintOptions {
  bool theorem1 = false;
  /// Also at both ends of the uncertainty set's mass range, where a held-out draw may fall
  /// (off only to repeat a tuning made before it existed: the committed study's TG-R).
  bool theorem1_mass_range = true;
  Theorem1Options theorem1_options;
  std::optional<double> max_infeasible_fraction;  ///< of a run's samples, in [0, 1)
  std::optional<double> max_peak_current;         ///< [A], > 0
  std::optional<double> max_tilt;                 ///< peak |phi|, |theta| [rad], in (0, pi/2)

  [[nodiscard]] bool any_run_limit() const {
    return max_infeasible_fraction || max_peak_current || max_tilt;
  }
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// What a run's limits are checked on.
struct RunMeasures {
  double infeasible_fraction = 0.0;
  double peak_current = 0.0;
  double peak_tilt = 0.0;
};

/// Summed relative violation of Theorem 1 over the masses (0 when met at every one): for each
/// unmet condition (rhs - lhs) / max(|rhs|, 1), an undefined right-hand side counting 1000.
[[nodiscard]] double theorem1_violation(const PcGains& gains, std::span<const double> masses,
                                        const Theorem1Options& options);

/// Summed relative excess of a run over the limits (0 within all).
[[nodiscard]] double run_excess(const ConstraintOptions& c, const RunMeasures& m);

[[nodiscard]] inline double theorem1_penalty(const DivergenceOptions& d, double violation) {
  return d.penalty * (3.0 + violation);
}
[[nodiscard]] inline double run_limit_penalty(const DivergenceOptions& d, double excess) {
  return d.penalty * (1.0 + excess / (1.0 + excess));
}

/// [validation]: the Monte-Carlo check every tune ends with, and `quadtune validate`'s defaults.
/// Besides diverging, a held-out run fails on the limits a flight must keep to be flown
/// (docs/jobs.md#validation):
/// - max_infeasible_fraction: a run whose share of samples at which some rotor would need a
///   speed outside [0, w_max] (a current above the motors' i(w_max), or reverse thrust) is
///   above this fails; the default 1 % tolerates the short saturation of a set-point step;
/// - theorem1 (PC only; unset = on for PC): a run whose drawn true mass breaks conditions
///   (41)-(43) of Theorem 1 fails, with [constraints]' epsilons.
struct ValidationOptions {
  long runs = 200;                    ///< 0: no validation after tuning
  std::optional<std::uint64_t> seed;  ///< unset: the uncertainty seed + 1 (never the tuning draws)
  double max_infeasible_fraction = 0.01;  ///< per run, in [0, 1]; 1: never fails
  std::optional<bool> theorem1;           ///< unset: true for PC, which alone has it
  [[nodiscard]] std::optional<std::string> validate() const;
  /// Whether Theorem 1 is checked for a job of `controller`.
  [[nodiscard]] bool theorem1_for(ControllerKind controller) const {
    return controller == ControllerKind::PC && theorem1.value_or(true);
  }
};

/// The [constraints] table: theorem1 and its constants, the per-run limits.
[[nodiscard]] const schema::Schema<ConstraintOptions>& constraint_options_schema();
/// The [validation] table: runs, seed, max_infeasible_fraction, theorem1.
[[nodiscard]] const schema::Schema<ValidationOptions>& validation_options_schema();

}  // namespace quadtune
