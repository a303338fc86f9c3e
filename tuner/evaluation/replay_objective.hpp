#pragma once
// Resume by replay (tuner/evaluation/checkpoint.hpp): the optimizer starts again from its seed, and this
// decorator answers the batches the log already holds, at once and checked against the points
// asked for, then hands every later batch to the live, logged objective.
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/evaluation/logged_objective.hpp"
#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

class ReplayObjective {
 public:
  /// `replay` and `live` must outlive this; `run_dir` names the run in messages.
  /// `values_per_point` as the log's (EvaluationLog).
  ReplayObjective(const std::vector<LoggedBatch>& replay, LoggedObjective& live,
                  std::filesystem::path run_dir, std::size_t values_per_point = 1);

  /// Throws TuneError when a replayed batch asks for other points than the log holds.
  void operator()(const std::vector<Eigen::VectorXd>& points, std::vector<double>& costs);

  /// A BatchObjective calling *this, which must outlive it.
  [[nodiscard]] BatchObjective objective();

  [[nodiscard]] bool replaying() const { return next_ < replay_.size(); }
  [[nodiscard]] long replayed_batches() const { return static_cast<long>(next_); }
  /// Of the batch answered last.
  [[nodiscard]] bool last_replayed() const { return last_replayed_; }
  [[nodiscard]] double last_elapsed() const { return last_elapsed_; }

 private:
  const std::vector<LoggedBatch>& replay_;
  LoggedObjective& live_;
  std::filesystem::path run_dir_;
  std::size_t stride_ = 1;
  size_t next_ = 0;
  bool last_replayed_ = false;
  double last_elapsed_ = 0.0;
};

}  // namespace quadtune
