#pragma once
// The verdict of a held-out validation (docs/jobs.md#validation), the one place that decides
// whether a gain set may be flown and says so: `tune`'s closing lines, `validate`,
// validation.json and .html, `results`, `status --json`, the dashboard and every export read
// it from here, so they can never disagree.
//
// A set is *worse than its base* when, on the same held-out draws, its median L is higher or
// it fails more runs. It is *refused* (export needs --force, `validate` exits 1) when it is
// worse than its base or when any of its held-out runs failed.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace quadtune {

/// The figures of one gain set's validation, as figures_json writes them.
struct ValidationFigures {
  std::size_t runs = 0;
  std::size_t failures = 0;
  std::size_t completed = 0;       ///< runs that flew to the end (a limit may still fail them)
  double failure_upper_95 = 1.0;   ///< one-sided 95 % Clopper-Pearson bound of the failures
  std::optional<double> median_L;  ///< over the completed runs
  std::optional<double> worst_L;
  double infeasible_fraction = 0.0;
  /// Runs that failed for each reason, in the order of validation_failure_kinds(); a run can
  /// fail for several.
  std::vector<std::pair<std::string, std::size_t>> reasons;
};

/// The reasons a held-out run can fail, as validation.json names them, in report order:
/// diverged, solver_failed, error, infeasible_current, theorem1.
[[nodiscard]] const std::vector<std::string>& validation_failure_kinds();
/// "diverged", "solver failed", "threw", "infeasible current", "Theorem 1".
[[nodiscard]] std::string failure_kind_text(const std::string& kind);

struct ValidationVerdict {
  ValidationFigures gains;              ///< the set validated (the tuned one after a tune)
  std::optional<ValidationFigures> base;  ///< the job's base gains on the same draws
  bool same_as_base = false;            ///< the set is the base itself: nothing to compare
  bool uncertainty = false;             ///< the draws came from the job's [uncertainty]
  std::string subject = "the gains";    ///< how sentences name the set: "the tuned gains"

  bool failed = false;         ///< some held-out run failed
  bool more_failures = false;  ///< more failed runs than the base
  bool higher_median = false;  ///< a higher held-out median L than the base
  std::optional<double> median_change;  ///< (median - base median) / base median

  [[nodiscard]] bool worse_than_base() const { return more_failures || higher_median; }
  /// Not to be flown: exports refuse it without --force, `validate` exits 1.
  [[nodiscard]] bool refused() const { return failed || worse_than_base(); }
  /// "passed", "failed" or "worse than base" (worse wins over failed).
  [[nodiscard]] std::string name() const;
  /// One line: "passed: 0 of 200 held-out runs failed (failure probability <= 1.49 % at 95 %);
  /// median L 55.1, 12 % below the base gains' 62.9".
  [[nodiscard]] std::string headline() const;
  /// The figures of each set, one line each: "tuned gains  0 of 200 failed (<= 1.49 % at
  /// 95 %), median L 90.06, worst L 95.3, infeasible 38 %"; then "base gains   ...".
  [[nodiscard]] std::vector<std::string> figure_lines() const;
  /// "warning: ..." sentences, one per problem; empty when the set passed.
  [[nodiscard]] std::vector<std::string> warnings() const;
};

/// Decides: worse when more failures or a higher median L than the base (nothing is
/// compared when same_as_base or without a base).
[[nodiscard]] ValidationVerdict validation_verdict(ValidationFigures gains,
                                                   std::optional<ValidationFigures> base,
                                                   bool same_as_base, bool uncertainty,
                                                   std::string subject);

/// The figures as JSON (runs, failures, completed, failure_upper_95, median_L, worst_L,
/// infeasible_fraction, failure_reasons) and back.
[[nodiscard]] nlohmann::json figures_json(const ValidationFigures& f);
[[nodiscard]] ValidationFigures figures_from_json(const nlohmann::json& j);

/// The `comparison` block of validation.json and best.json's `validation`: the verdict's
/// name, the flags, the headline and the warnings (what readers print; they are recomputed
/// from the figures by verdict_of_summary, never trusted from the file).
[[nodiscard]] nlohmann::json comparison_json(const ValidationVerdict& v);

/// The verdict as a validation summary: figures_json of the set, `uncertainty`, `subject`,
/// `same_as_base`, `base` (figures or null) and `comparison`; verdict_of_summary reads it back.
[[nodiscard]] nlohmann::json verdict_summary_json(const ValidationVerdict& v);

/// The verdict of a validation summary (best.json's `validation`, or validation.json):
/// its figures, `base`, `same_as_base`, `uncertainty` and `subject`. nullopt when it holds
/// none (null, no `runs`: e.g. {"error": ...} when the validation could not run). A summary
/// written before base comparisons existed gives a verdict without a base.
[[nodiscard]] std::optional<ValidationVerdict> verdict_of_summary(const nlohmann::json& summary);

/// The lines a terminal or a file header shows: `lead` + the headline, each figure line after
/// `indent`, each warning after `warning_indent` (tune and status align them to their own
/// columns; a file header takes the defaults).
[[nodiscard]] std::vector<std::string> verdict_lines(const ValidationVerdict& v,
                                                     const std::string& lead = "validation ",
                                                     const std::string& indent = "  ",
                                                     const std::string& warning_indent = "");

}  // namespace quadtune
