#pragma once
// When an optimization run ends. Every rule is checked after each evaluated batch (and the
// generation rules after each completed generation); whichever fires first ends the run and
// the result says which (StopReason).
#include <optional>
#include <string>

namespace quadtune {

namespace schema {
template <class S>
struct Schema;
}

struct StopCriteria {
  long max_evaluations = 0;    ///< objective evaluations; 0 = no limit. Never exceeded.
  long max_generations = 0;    ///< completed generations; 0 = no limit
  std::optional<double> target_cost;  ///< stop once the best cost is <= this (the paper's rule)
  double wall_seconds = 0.0;   ///< wall-clock budget [s]; 0 = no limit
  long stagnation_generations = 0;  ///< stop after this many generations without improvement; 0 = off
  /// An improvement counts when it lowers the best cost by more than this fraction of |best|.
  double stagnation_tolerance = 1e-9;

  /// At least one of max_evaluations, max_generations, wall_seconds must be set so that every
  /// run ends. nullopt when valid; else "budget.<field> = <value>: ..." (stop_criteria_schema()).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The [budget] table.
[[nodiscard]] const schema::Schema<StopCriteria>& stop_criteria_schema();

enum class StopReason {
  MaxEvaluations,  ///< the evaluation budget (or: the next batch would exceed it)
  MaxGenerations,
  TargetReached,
  WallClock,
  Stagnation,
  Interrupted,     ///< RunHooks::should_stop returned true (e.g. SIGINT)
  Converged,       ///< the method's own convergence test (NLopt xtol/ftol, roundoff)
  Failed,          ///< the objective or a hook threw, or NLopt rejected the set-up
};

/// "max_evaluations", "max_generations", "target_reached", "wall_clock", "stagnation",
/// "interrupted", "converged", "failed".
[[nodiscard]] const char* stop_reason_name(StopReason reason);

/// Inverse of stop_reason_name; nullopt for an unknown name.
[[nodiscard]] std::optional<StopReason> stop_reason_from_name(const std::string& name);

}  // namespace quadtune
