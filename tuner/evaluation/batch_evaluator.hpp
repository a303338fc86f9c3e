#pragma once
// Evaluates a population of a pointwise cost (a test function, any black box) in parallel,
// writing each cost by index: the schedule cannot change the result, so a run gives the same
// numbers on 1 thread or 32. Tuning jobs go through TuningObjective and a SimulationBackend
// instead; both use the same thread pool and the same guard (tuner/evaluation/guarded.hpp).
//
// A pointwise cost that is not finite (NaN, +-inf) or throws becomes `penalty`, a finite
// value the optimizers can compare, and is counted; the run goes on.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tuner/optimizers/optimizer.hpp"
#include "tuner/evaluation/thread_pool.hpp"

namespace quadtune {

struct BatchEvaluatorOptions {
  int threads = 0;         ///< worker threads; 0 = all cores, 1 = serial on the calling thread
  double penalty = 1e12;   ///< cost given to a non-finite or throwing evaluation

  [[nodiscard]] std::optional<std::string> validate() const;
};

class BatchEvaluator {
 public:
  /// Must be safe to call from several threads at once (no shared mutable state).
  using PointObjective = std::function<double(const Eigen::VectorXd& unit_point)>;

  /// Throws std::invalid_argument when the options are invalid.
  explicit BatchEvaluator(PointObjective f, BatchEvaluatorOptions options = {});
  ~BatchEvaluator();
  BatchEvaluator(const BatchEvaluator&) = delete;
  BatchEvaluator& operator=(const BatchEvaluator&) = delete;

  /// costs is resized to points.size(). Never throws for a failing point.
  void operator()(const std::vector<Eigen::VectorXd>& points, std::vector<double>& costs);

  /// A BatchObjective that calls this evaluator; it refers to *this, which must outlive it.
  [[nodiscard]] BatchObjective objective();

  [[nodiscard]] long evaluations() const { return evaluations_; }
  [[nodiscard]] long nan_count() const { return nan_count_; }        ///< non-finite results
  [[nodiscard]] long exception_count() const { return exception_count_; }
  /// The first failure seen ("point 3: <what()>" or "point 3: cost nan"): the lowest index of
  /// the first batch that had one, so it does not depend on the schedule either.
  [[nodiscard]] const std::string& first_error() const { return first_error_; }
  [[nodiscard]] const BatchEvaluatorOptions& options() const { return options_; }

 private:
  PointObjective f_;
  BatchEvaluatorOptions options_;
  std::unique_ptr<ThreadPool> pool_;
  long evaluations_ = 0;
  long nan_count_ = 0;
  long exception_count_ = 0;
  std::string first_error_;
};

}  // namespace quadtune
