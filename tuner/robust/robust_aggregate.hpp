#pragma once
// One number from a candidate's costs over the scenario set (docs/robust.md#aggregates).
// Scenario i has cost x_i and weight w_i >= 0 (normalised to p_i = w_i / sum w):
//
//   mean           sum p_i x_i
//   worst          max over p_i > 0 of x_i
//   cvar           Rockafellar–Uryasev CVaR at level alpha of the discrete distribution:
//                  min_c  c + 1/(1 - alpha) sum p_i (x_i - c)+
//                  = the mean of the worst (1 - alpha) of the probability mass, the sample at
//                  the boundary counted with the fraction of its mass that fits
//   mean_plus_std  mean + kappa * sqrt(sum p_i (x_i - mean)^2)   (the population std of the
//                  weighted set: the scenarios are the distribution, not a sample of one)
//
// Non-finite costs propagate (a NaN stays NaN); the caller maps divergence to its penalty.
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <vector>

#include "core/enum_table.hpp"
#include "tuner/pareto/objective_terms.hpp"

namespace quadtune {

enum class AggregateKind { Mean, Worst, CVaR, MeanPlusStd };

/// `aggregate = "mean"`, `"worst"`, `"cvar"`, `"mean_plus_std"`.
[[nodiscard]] const EnumTable<AggregateKind>& aggregate_kind_table();
/// "mean" / "worst" / "cvar" / "mean_plus_std".
[[nodiscard]] const char* aggregate_kind_name(AggregateKind kind);

/// [objective] in a job file (aggregate_options_schema()).
struct AggregateOptions {
  AggregateKind kind = AggregateKind::Mean;
  double alpha = 0.9;  ///< cvar level in (0, 1): the worst 1 - alpha of the mass counts
  double kappa = 1.0;  ///< mean_plus_std: weight of the std, >= 0
  /// "single": the aggregate of each run's objective is the cost; "pareto": each of
  /// `objectives` is aggregated alike and the job's result is a front (docs/pareto.md).
  ObjectiveMode mode = ObjectiveMode::Single;
  std::vector<ObjectiveTerm> objectives;  ///< pareto only: at least two, each once

  /// Empty when usable; otherwise "objective.<key> = <value>: <what is wanted>".
  [[nodiscard]] std::optional<std::string> validate() const;
};

namespace schema {
template <class S>
struct Schema;
}
/// [objective]: aggregate, cvar_level (cvar only), kappa (mean_plus_std only), mode,
/// objectives (pareto only; read by the job reader, a Custom field).
[[nodiscard]] const schema::Schema<AggregateOptions>& aggregate_options_schema();

/// Throws std::invalid_argument when options are invalid, `costs` is empty, `weights` is
/// neither empty (equal weights) nor of the same size, or a weight is negative, non-finite,
/// or all are zero.
[[nodiscard]] double aggregate(const AggregateOptions& options, std::span<const double> costs,
                               std::span<const double> weights = {});

}  // namespace quadtune
