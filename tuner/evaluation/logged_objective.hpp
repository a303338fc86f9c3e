#pragma once
// A decorator on the live objective: times every batch it evaluates and appends it to the
// run's evaluation log (tuner/evaluation/checkpoint.hpp), so an interrupted run can be replayed.
#include <chrono>
#include <vector>

#include <Eigen/Core>

#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/optimizers/optimizer.hpp"

namespace quadtune {

class LoggedObjective {
 public:
  /// `previous_elapsed`: the wall time the run had used before this session [s].
  LoggedObjective(EvaluationLog& log, BatchObjective live, double previous_elapsed);

  /// Evaluates and logs the batch; returns the run's elapsed time after it [s].
  double operator()(const std::vector<Eigen::VectorXd>& points, std::vector<double>& costs,
                    std::uint64_t points_hash);

  [[nodiscard]] long live_evaluations() const { return live_evals_; }
  [[nodiscard]] double live_seconds() const { return live_time_; }
  /// Live evaluations per second of evaluation time; 0 before the first batch.
  [[nodiscard]] double rate() const { return live_time_ > 0 ? live_evals_ / live_time_ : 0.0; }
  [[nodiscard]] double session_seconds() const;

 private:
  EvaluationLog& log_;
  BatchObjective live_;
  double previous_elapsed_;
  std::chrono::steady_clock::time_point t0_;
  long live_evals_ = 0;
  double live_time_ = 0.0;
};

}  // namespace quadtune
