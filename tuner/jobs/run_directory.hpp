#pragma once
// A tuning run's output folder: the policy (never overwrite a run, never resume another job's)
// and the names of the files in it (docs/jobs.md#outputs):
//   job.toml       the job as submitted (a resume checks it did not change)
//   best.json      the tuned gain set + job, seed, cost terms per scenario, stop reason
//   history.csv    tuner/jobs/run_history.hpp
//   summary.json   the whole run: optimizer, stop reason and sentence, timings, counts
//   tune.log       the log
//   evaluations.log, checkpoint.json   tuner/evaluation/checkpoint.hpp
#include <filesystem>
#include <stdexcept>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace quadtune {

/// A run that failed: it cannot write its folder, its checkpoint does not match, the
/// optimizer failed ("tuning failed: ...").
struct TuneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A run refused before it starts, with nothing run or written: the output directory holds
/// another run, nothing to resume, the job changed, the run already finished (bad input).
struct TuneRefused : TuneError {
  using TuneError::TuneError;
};

class RunDirectory {
 public:
  /// A new run in `dir`: refuses a folder that exists and is not empty, creates it, writes
  /// job.toml. Throws TuneRefused, or TuneError when the folder cannot be made.
  static RunDirectory start(const std::filesystem::path& dir, const std::string& job_text);

  /// Continues the run in `dir`: needs its checkpoint, the same job.toml and no best.json.
  /// Throws TuneRefused.
  static RunDirectory resume(const std::filesystem::path& dir, const std::string& job_text);

  [[nodiscard]] const std::filesystem::path& path() const { return dir_; }
  [[nodiscard]] std::filesystem::path job_file() const { return dir_ / "job.toml"; }
  [[nodiscard]] std::filesystem::path best_file() const { return dir_ / "best.json"; }
  [[nodiscard]] std::filesystem::path history_file() const { return dir_ / "history.csv"; }
  [[nodiscard]] std::filesystem::path summary_file() const { return dir_ / "summary.json"; }
  [[nodiscard]] std::filesystem::path log_file() const { return dir_ / "tune.log"; }

  /// Atomic writes (temporary file, fsync, rename): a reader never sees half a file.
  void write_summary(const nlohmann::json& j) const;
  void write_best(const nlohmann::json& j) const;

 private:
  explicit RunDirectory(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path dir_;
};

/// The best.json of a finished run in `dir`; throws std::runtime_error when it is missing or
/// is not a JSON object.
nlohmann::json read_best_json(const std::filesystem::path& dir);

}  // namespace quadtune
