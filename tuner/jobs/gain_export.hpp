#pragma once
// A tuned gain set in the forms users load elsewhere (docs/gains.md#exports): JSON (the
// gain-set schema), CSV, YAML, a C++ header with a constexpr struct for flight code, a ROS 2
// parameters file, a MATLAB/Simulink workspace script, and for the px4 controller a
// QGroundControl .params file or `param set` lines for PX4's shell, each with the rollback file
// that restores the values the tuning run started from (docs/px4.md).
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <filesystem>

#include "core/enum_table.hpp"
#include "core/gain_set.hpp"
#include "tuner/robust/validation_verdict.hpp"

namespace quadtune {

enum class ExportFormat { Json, Csv, Yaml, Cpp, Ros2, Matlab, Px4Params, Px4Shell };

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
  /// px4-params: the MAVLink system and component id of every row (0..255). QGroundControl
  /// loads the rows of the vehicle it is connected to, so 1 / 1 suits a single vehicle.
  int sysid = 1, compid = 1;
  /// The gains written by the formats that write a selection: the rows of px4-params and
  /// px4-shell, the fields of cpp, ros2 and matlab. Empty: every gain of the set. json, csv and
  /// yaml always write the whole set, so that it reads back as the same gain set.
  std::vector<std::string> only;
  /// px4-params, px4-shell: header comment lines after the name and source, before the
  /// validation's (the job, which rows and why; a rollback says what it undoes).
  std::vector<std::string> notes;

  /// Empty, or what is wrong, naming `--node`, `--sysid` or `--compid`.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// A gain file as `export` reads it: the set and the validation it carries (best.json's
/// `validation`, or the `validation` metadata of an exported JSON). Throws GainSetError.
struct ExportSource {
  GainSet gains;
  ExportValidation validation;
  std::string job;                 ///< best.json's "job"; empty for other files
  std::vector<std::string> tuned;  ///< best.json's "free": what the run tuned; empty for other files
  /// best.json's "base_values": the tuned gains' values before the run, what a rollback
  /// restores; empty for a file without them (other files, a best.json of an older quadtune).
  std::map<std::string, double> base_values;
};
[[nodiscard]] ExportSource read_export_source(const std::filesystem::path& file);

/// Why a set must not be exported without --force (its validation failed, or it is worse
/// than its base: ValidationVerdict::refused), naming the file; nullopt when it may be.
[[nodiscard]] std::optional<std::string> export_refusal(const ExportValidation& v,
                                                        const std::string& file);

/// The comment lines about the validation a file header carries (without comment markers).
[[nodiscard]] std::vector<std::string> export_validation_lines(const ExportValidation& v);

/// `--format json|csv|yaml|cpp|ros2|matlab|px4-params|px4-shell`.
const EnumTable<ExportFormat>& export_format_table();
/// The text of `g` in format `f`. Throws std::invalid_argument for a px4 format of a set that is
/// not the px4 controller's (export_mismatch) or a name in `o.only` the set does not hold.
std::string export_gain_set(const GainSet& g, ExportFormat f, const ExportOptions& o = {});

/// Why `g` cannot be written as `f` ("px4-params exports the px4 controller's parameters;
/// FILE holds pc gains"), naming `file`; nullopt when it can.
[[nodiscard]] std::optional<std::string> export_mismatch(const GainSet& g, ExportFormat f, const std::string& file);

/// Which gains an export of a px4 set writes where it writes a selection, and the header line
/// that says which: the run's tuned parameters (best.json "free"), or, for a file without
/// them (a .params file, a px4 gain-set JSON), every parameter whose value differs from the
/// x500's boot value. Empty names for any other controller (every gain is written).
struct ExportSelection {
  std::vector<std::string> names;
  std::string note;
};
[[nodiscard]] ExportSelection export_selection(const ExportSource& src);

/// `src`'s options as `quadtune export` sets them: the selection, the job and the validation.
[[nodiscard]] ExportOptions export_options_for(const ExportSource& src, ExportOptions o = {});

/// The gains a rollback file restores: `src`'s set with each tuned gain at its base value
/// (best.json "base_values"); or, when there are none to restore, the sentence saying why.
struct Rollback {
  std::optional<GainSet> gains;
  std::string missing;  ///< why there is no rollback, naming the file
};
[[nodiscard]] Rollback rollback_of(const ExportSource& src, const std::string& file);

/// Where the rollback of an export to `out` goes: ".rollback" before the extension
/// ("tuned.params" -> "tuned.rollback.params", "tuned.txt" -> "tuned.rollback.txt"); a
/// px4-params file without an extension gets ".rollback.params", so that QGroundControl's file
/// dialog, which lists *.params, shows it.
[[nodiscard]] std::filesystem::path rollback_path(const std::filesystem::path& out, ExportFormat f);

/// The header notes of a rollback file, naming the export it undoes.
[[nodiscard]] std::vector<std::string> rollback_notes(const ExportSource& src, const std::filesystem::path& undone);

}  // namespace quadtune
