#pragma once
// Checkpoint and resume by replay.
//
// Every optimizer here asks for points that depend only on its seed and the costs it was
// given. So a run is fully described by the sequence of batch costs: to resume, the optimizer
// starts again from its seed and a ReplayObjective answers the batches already evaluated from
// the log, instantly, until the log is exhausted; then evaluation goes on live. The resumed
// run ends with exactly the result of an uninterrupted one, for cuckoo search and NLopt alike.
//
// On disk, in the run's output directory:
//   evaluations.log  append-only, one line per batch: "<points hash> <elapsed s> <n> <c_1..c_n>"
//                    (costs printed with 17 significant digits: exact round trip)
//   checkpoint.json  written atomically (temporary file, fsync, rename) after the log is
//                    flushed: how many batches and bytes of the log are valid, best so far.
// A crash between the two leaves a log longer than the checkpoint says; the tail is ignored.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

struct LoggedBatch {
  std::uint64_t points_hash = 0;  ///< of the exact bits of the batch's unit points
  double elapsed_s = 0.0;         ///< wall time of the original run when it was evaluated
  std::vector<double> costs;
};

/// FNV-1a over the bytes of every coordinate, in order.
std::uint64_t hash_points(const std::vector<Eigen::VectorXd>& points);

/// Writes `text` to `file` atomically: temporary file in the same folder, fsync, rename.
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

struct CheckpointState {
  long batches = 0;
  long log_bytes = 0;
  long evaluations = 0;
  std::optional<double> best_cost;
  nlohmann::json extra;  ///< the caller's (best gains so far, job name, status)
};

class EvaluationLog {
 public:
  /// Opens (creating) the log and checkpoint in `dir`. With `resume`, reads the valid part.
  /// `values_per_point`: what a batch logs per point, 1 (its cost) or more (a Pareto job's
  /// objectives, violation and run extremes, tuner/jobs/pareto_run.hpp); only with 1 is there
  /// a best cost.
  EvaluationLog(const std::filesystem::path& dir, bool resume, std::size_t values_per_point = 1);
  ~EvaluationLog();
  EvaluationLog(const EvaluationLog&) = delete;
  EvaluationLog& operator=(const EvaluationLog&) = delete;

  const std::vector<LoggedBatch>& replay() const { return replay_; }

  /// Appends one batch (buffered) and counts it.
  void append(const LoggedBatch& b);

  /// Flushes and fsyncs the log, then writes checkpoint.json atomically.
  void checkpoint(const nlohmann::json& extra);

  long batches() const { return batches_; }
  long evaluations() const { return evaluations_; }
  std::optional<double> best() const { return best_; }

  static std::filesystem::path checkpoint_file(const std::filesystem::path& dir) {
    return dir / "checkpoint.json";
  }
  static std::filesystem::path log_file(const std::filesystem::path& dir) {
    return dir / "evaluations.log";
  }

 private:
  std::filesystem::path dir_;
  std::FILE* log_ = nullptr;
  std::vector<LoggedBatch> replay_;
  long batches_ = 0;
  long bytes_ = 0;
  long evaluations_ = 0;
  std::optional<double> best_;
  std::size_t stride_ = 1;
};

}  // namespace quadtune
