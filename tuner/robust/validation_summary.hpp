#pragma once
// The summary of a held-out validation (tuner/robust/validation.hpp), as one typed value: what
// `tune` returns and prints, what best.json's `validation` and the head of validation.json
// hold, what `validate --json` prints and what the study reads back from validation.json. One
// writer (to_json) and one reader (validation_summary_from_json, read_validation_summary), so
// no caller takes the JSON apart by hand.
//
// Its JSON: the verdict's summary (verdict_summary_json: runs, failures, completed,
// failure_upper_95, median_L, worst_L, infeasible_fraction, failure_reasons, uncertainty,
// subject, same_as_base, base, comparison), then `seed`, `limits` and, with a base,
// `base.gains_file`. The comparison is written for people and tools, never read back: the
// verdict is recomputed from the figures (verdict_of_summary).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/theorem1.hpp"
#include "tuner/robust/validation_verdict.hpp"

namespace quadtune {

/// The limits a held-out run that flew to the end is held to (ValidationOptions, resolved
/// for the job's controller).
struct ValidationLimits {
  double max_infeasible_fraction = 0.01;  ///< 1: off
  bool theorem1 = false;                  ///< PC: conditions (41)-(43) at the drawn mass
  Theorem1Options theorem1_options;       ///< [constraints]' epsilons
};

struct ValidationSummary {
  /// The set's figures, its base's on the same draws, and what they decide.
  ValidationVerdict verdict;
  std::uint64_t seed = 0;  ///< the held-out draws'
  /// The limits the runs were held to; none only in a validation.json written before the
  /// limits existed.
  std::optional<ValidationLimits> limits;
  /// With a base: where its gains came from ("paper": the paper's gains, else a file).
  std::optional<std::string> base_gains_file;
};

/// The one writer: the JSON above.
[[nodiscard]] nlohmann::json to_json(const ValidationSummary& s);

/// The one reader. `source` names the document in errors ("runs/x/validation.json"). Throws
/// std::runtime_error naming the source and the key when a key every summary carries is
/// missing (runs, failures, completed, failure_upper_95, median_L, worst_L,
/// infeasible_fraction, seed) or any key has the wrong type: "v.json: failures = \"2\":
/// expected a whole number >= 0". Keys that summaries written before the base comparison
/// lack (failure_reasons, uncertainty, subject, same_as_base, base, limits) take the
/// verdict's defaults.
[[nodiscard]] ValidationSummary validation_summary_from_json(const nlohmann::json& j, const std::string& source);

/// validation_summary_from_json of a validation.json; throws std::runtime_error naming the
/// file when it cannot be read or is not JSON.
[[nodiscard]] ValidationSummary read_validation_summary(const std::filesystem::path& file);

}  // namespace quadtune
