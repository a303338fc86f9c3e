#pragma once
// The interface every optimizer (cuckoo search, each NLopt algorithm) implements. It knows
// nothing of quadrotors: it minimises a cost over the unit cube [0, 1]^dim (SearchSpace maps
// the cube to gains).
//
// Determinism and replay: the points an optimizer asks for are a function of its seed and of
// the costs it has been given back, nothing else (not the thread count, not timing). Only
// the wall-clock rule reads the clock. So a run can be resumed by replaying it from the same
// seed with a cache that answers already-evaluated batches at once.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tuner/optimizers/stop_criteria.hpp"

namespace quadtune {

/// Costs of a whole batch (a population) at once; the implementer may evaluate in parallel
/// (see BatchEvaluator). `costs` arrives sized like `unit_points`; write costs[i] for
/// unit_points[i]. Lower is better; NaN is treated as +infinity. Throwing fails the run.
using BatchObjective =
    std::function<void(const std::vector<Eigen::VectorXd>& unit_points, std::vector<double>& costs)>;

/// One line of the run history. Cuckoo search writes one per evaluated batch; NLopt, which
/// evaluates one point at a time, one per group of NloptOptions::record_every evaluations.
struct BatchRecord {
  long generation = 0;    ///< generation the batch belongs to (0 = the initial population)
  long evaluations = 0;   ///< evaluations so far, this batch included
  double best = 0.0;      ///< best cost so far
  double median = 0.0;    ///< median cost of this batch
  double elapsed_s = 0.0; ///< wall time since the run started [s] (the one non-reproducible field)
};

struct OptimizerResult {
  Eigen::VectorXd best_unit;  ///< best point evaluated, unit cube (empty if none was)
  double best_cost = 0.0;     ///< +inf if nothing was evaluated
  long evaluations = 0;
  long generations = 0;       ///< completed generations
  StopReason reason = StopReason::Failed;
  std::string message;        ///< detail: the error for Failed, NLopt's code for Converged
  double elapsed_s = 0.0;     ///< [s]
  std::vector<BatchRecord> history;
};

/// "the evaluation budget of 3000 was used (2985 evaluations)" and the like, for logs and
/// summaries.
[[nodiscard]] std::string stop_reason_sentence(const OptimizerResult& result,
                                               const StopCriteria& stop);

/// One batch through the objective, as every optimizer that runs its own loop asks for it:
/// `costs` sized like `points` and set to +inf first, the objective called, a wrong number of
/// costs thrown as std::runtime_error ("returned 3 costs for 4 points"), NaN made +inf, and
/// result.evaluations advanced by the batch.
void evaluate_batch(const BatchObjective& objective, const std::vector<Eigen::VectorXd>& points,
                    std::vector<double>& costs, OptimizerResult& result);

/// result.best_cost and best_unit after a batch: its first point of lowest cost, if below the
/// best so far (or the first point of all when nothing was kept yet).
void keep_best(const std::vector<Eigen::VectorXd>& points, const std::vector<double>& costs,
               OptimizerResult& result);

/// Call only inside a catch block: marks `result` failed, with the exception being handled
/// named as thrown by `stage` ("the objective", "the on_batch hook") after the evaluations so
/// far. The one wording of a failed run for the optimizers that run their own loop.
void fail_with_current_exception(OptimizerResult& result, const char* stage);

struct RunHooks {
  /// After each history record (progress, history file, checkpoint). `so_far` holds the
  /// best, counts and history up to now; its reason and message are not set yet. Throwing
  /// fails the run.
  std::function<void(const BatchRecord&, const OptimizerResult& so_far)> on_batch;
  /// Polled after each batch (after each evaluation for NLopt); true ends the run as
  /// StopReason::Interrupted, e.g. after SIGINT.
  std::function<bool()> should_stop;
};

class Optimizer {
 public:
  virtual ~Optimizer();
  /// "csa", or the NLopt algorithm name ("GN_DIRECT_L").
  [[nodiscard]] virtual std::string name() const = 0;
  /// Minimises over [0, 1]^dim. x0_unit: a start point (local methods start there, cuckoo
  /// search puts it in nest 0, global NLopt methods ignore it). Throws std::invalid_argument
  /// for a bad set-up (invalid criteria, dim < 1, x0 of the wrong size or outside the cube);
  /// everything that goes wrong during the run is reported in the result (StopReason::Failed).
  [[nodiscard]] virtual OptimizerResult minimize(const BatchObjective& objective, int dim,
                                                 const std::optional<Eigen::VectorXd>& x0_unit,
                                                 const StopCriteria& stop,
                                                 const RunHooks& hooks) = 0;
};

/// Median of the values (mean of the middle two for an even count); NaN counts as +inf.
[[nodiscard]] double median_of(std::span<const double> values);

/// The bookkeeping both optimizers share, so that they record and stop alike: the clock,
/// history records, the on_batch hook and the stopping rules.
class RunMonitor {
 public:
  /// Starts the clock.
  RunMonitor(const StopCriteria& stop, const RunHooks& hooks);

  [[nodiscard]] double elapsed_s() const;

  /// Appends a record (best and evaluations read from `result`, which the caller has
  /// updated) and calls on_batch.
  void record(OptimizerResult& result, long generation, std::span<const double> batch_costs);

  /// The rule that ends the run now, if any. Called after each batch; `generation_end` when a
  /// generation just completed (max_generations, stagnation); `next_batch` is the size of the
  /// batch that would come next (a batch that would exceed max_evaluations is not started).
  /// Precedence: interrupted, target, max_generations, max_evaluations, stagnation, wall clock.
  [[nodiscard]] std::optional<StopReason> check(const OptimizerResult& result, bool generation_end,
                                                long next_batch);

 private:
  const StopCriteria& stop_;
  const RunHooks& hooks_;
  double start_s_;
  std::optional<double> stagnation_ref_;
  long stagnation_ref_generation_ = 0;
};

/// Throws std::invalid_argument unless the criteria are valid, dim >= 1 and x0 (if any) has
/// size dim with every coordinate in [0, 1].
void check_minimize_arguments(int dim, const std::optional<Eigen::VectorXd>& x0_unit,
                              const StopCriteria& stop);

}  // namespace quadtune
