#pragma once
// A JobSpec as a job file: the TOML text that parse_job_text() reads back to the same JobSpec
// (docs/jobs.md). For the study's job files, the tests' and the benchmarks' jobs
// (tests/support/job_builder.hpp), and any tool that makes jobs in code.
//
// The writer is driven by the schemas the reader reads (core/schema.hpp): every scalar key of
// every table is written from its field table, so a new key needs no edit here. The keys the
// reader reads by hand (the schemas' Custom fields: output, the free gains and their bounds,
// the profile and waypoints, a scenario's label and weight, the distributions) are written by
// hand, each next to the rule of the reader it inverts; a Custom field the writer does not
// know stops it (std::logic_error), so a new one is never dropped without a word.
//
// What a job file cannot say is refused (std::invalid_argument) rather than written into a
// file that reads back differently: scenarios that differ in a table the file shares between
// them ([vehicle], [controller.options], [task], [cost], [simulation]), a key set where it
// does not apply, base gains named "paper" that are not the paper's, a search space that
// [controller] cannot describe, an optimizer option the chosen algorithm does not read, a
// number that is not finite. Not written, because no job-file key holds them: JobSpec::file
// and base_dir, OptimizerOptions::seed and dim (the reader sets them from `seed` and the free
// gains) and the `auto` portfolio's options (fixed, docs/optimizers.md#auto).
#include <filesystem>
#include <optional>
#include <string>

#include "tuner/jobs/job.hpp"

namespace quadtune {

struct JobTomlOptions {
  /// A comment block at the top of the file, each line written as "# <line>" (empty: none).
  std::string comment;
  /// Every key, defaults included: a canonical form, equal for equal JobSpecs. Otherwise
  /// only the keys whose values differ from their defaults (and the required ones, and
  /// `algorithm`), as a person would write the file.
  bool all_keys = false;
  /// The folder the file will be read from: a base_gains file is written relative to it
  /// (when both paths are absolute, or both relative). Unset: the spec's base_dir.
  std::optional<std::filesystem::path> base_dir;
};

/// The job file of `job`; parse_job_text() of it, from the folder of options.base_dir, gives
/// `job` back, and writing that again gives the same text. Throws std::invalid_argument for
/// a JobSpec no job file can describe (above), naming the key.
[[nodiscard]] std::string job_toml(const JobSpec& job, const JobTomlOptions& options = {});

}  // namespace quadtune
