#pragma once
// A tuned gain set in the forms users load elsewhere (docs/gains.md#exports): JSON (the
// gain-set schema), CSV, YAML, a C++ header with a constexpr struct for flight code, a ROS 2
// parameters file, or a MATLAB/Simulink workspace script.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <filesystem>

#include "core/enum_table.hpp"
#include "core/gain_set.hpp"
#include "tuner/robust/validation_verdict.hpp"

namespace quadtune {

enum class ExportFormat { Json, Csv, Yaml, Cpp, Ros2, Matlab };

/// What an exported file says about the set's held-out validation: the verdict and bound
/// (and the base comparison) in its header comment, or in its metadata for JSON; CSV has
/// neither and carries none.
struct ExportValidation {
  std::optional<ValidationVerdict> verdict;  ///< none: the gain file carries no validation
  std::string missing = "carries no held-out validation";  ///< why there is none
  bool forced = false;  ///< exported with --force although the verdict refuses the set
};

struct ExportOptions {
  /// ROS 2: the node whose parameters the file sets (a node name, optionally with its
  /// namespace: "quadtune_controller", "/uav1/attitude_controller").
  std::string node = "quadtune_controller";
  /// Unset: no validation lines (a library caller's plain export).
  std::optional<ExportValidation> validation;

  /// Empty, or what is wrong, naming `--node`.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// A gain file as `export` reads it: the set and the validation it carries (best.json's
/// `validation`, or the `validation` metadata of an exported JSON). Throws GainSetError.
struct ExportSource {
  GainSet gains;
  ExportValidation validation;
};
[[nodiscard]] ExportSource read_export_source(const std::filesystem::path& file);

/// Why a set must not be exported without --force (its validation failed, or it is worse
/// than its base: ValidationVerdict::refused), naming the file; nullopt when it may be.
[[nodiscard]] std::optional<std::string> export_refusal(const ExportValidation& v,
                                                        const std::string& file);

/// The comment lines about the validation a file header carries (without comment markers).
[[nodiscard]] std::vector<std::string> export_validation_lines(const ExportValidation& v);

/// `--format json|csv|yaml|cpp|ros2|matlab`.
const EnumTable<ExportFormat>& export_format_table();
std::string export_gain_set(const GainSet& g, ExportFormat f, const ExportOptions& o = {});

}  // namespace quadtune
