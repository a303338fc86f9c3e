#include "tuner/optimizers/optimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace quadtune {

Optimizer::~Optimizer() = default;

namespace {
double now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}
}  // namespace

std::string stop_reason_sentence(const OptimizerResult& r, const StopCriteria& stop) {
  std::ostringstream os;
  switch (r.reason) {
    case StopReason::MaxEvaluations:
      os << "the evaluation budget of " << stop.max_evaluations << " was used (" << r.evaluations
         << " evaluations)";
      break;
    case StopReason::MaxGenerations:
      os << "the generation limit of " << stop.max_generations << " was reached";
      break;
    case StopReason::TargetReached:
      os << "the best cost " << r.best_cost << " reached the target "
         << stop.target_cost.value_or(std::numeric_limits<double>::quiet_NaN()) << " after "
         << r.evaluations << " evaluations";
      break;
    case StopReason::WallClock:
      os << "the wall-clock budget of " << stop.wall_seconds << " s ran out (" << r.evaluations
         << " evaluations)";
      break;
    case StopReason::Stagnation:
      os << "the best cost improved by less than " << stop.stagnation_tolerance
         << " (relative) in " << stop.stagnation_generations << " generations";
      break;
    case StopReason::Interrupted:
      os << "the run was interrupted after " << r.evaluations << " evaluations";
      break;
    case StopReason::Converged:
      os << "the optimizer converged";
      if (!r.message.empty()) os << " (" << r.message << ")";
      break;
    case StopReason::Failed:
      os << "the run failed: " << (r.message.empty() ? "no detail" : r.message);
      break;
  }
  return os.str();
}

void evaluate_batch(const BatchObjective& objective, const std::vector<Eigen::VectorXd>& points,
                    std::vector<double>& costs, OptimizerResult& result) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  costs.assign(points.size(), inf);
  objective(points, costs);
  if (costs.size() != points.size()) {
    std::ostringstream os;
    os << "returned " << costs.size() << " costs for " << points.size() << " points";
    throw std::runtime_error(os.str());
  }
  for (double& c : costs)
    if (std::isnan(c)) c = inf;
  result.evaluations += static_cast<long>(points.size());
}

void keep_best(const std::vector<Eigen::VectorXd>& points, const std::vector<double>& costs,
               OptimizerResult& result) {
  for (std::size_t i = 0; i < costs.size(); ++i) {
    if (costs[i] < result.best_cost || result.best_unit.size() == 0) {
      result.best_cost = costs[i];
      result.best_unit = points[i];
    }
  }
}

void fail_with_current_exception(OptimizerResult& result, const char* stage) {
  result.reason = StopReason::Failed;
  try {
    throw;
  } catch (const std::exception& e) {
    result.message = std::string(stage) + " threw after " + std::to_string(result.evaluations) +
                     " evaluations: " + e.what();
  } catch (...) {
    result.message = std::string(stage) + " threw a non-standard exception after " +
                     std::to_string(result.evaluations) + " evaluations";
  }
}

double median_of(std::span<const double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v(values.begin(), values.end());
  for (double& x : v)
    if (std::isnan(x)) x = std::numeric_limits<double>::infinity();
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

RunMonitor::RunMonitor(const StopCriteria& stop, const RunHooks& hooks)
    : stop_(stop), hooks_(hooks), start_s_(now_s()) {}

double RunMonitor::elapsed_s() const { return now_s() - start_s_; }

void RunMonitor::record(OptimizerResult& result, long generation, std::span<const double> costs) {
  BatchRecord rec;
  rec.generation = generation;
  rec.evaluations = result.evaluations;
  rec.best = result.best_cost;
  rec.median = median_of(costs);
  rec.elapsed_s = elapsed_s();
  result.elapsed_s = rec.elapsed_s;
  result.history.push_back(rec);
  if (hooks_.on_batch) hooks_.on_batch(rec, result);
}

std::optional<StopReason> RunMonitor::check(const OptimizerResult& result, bool generation_end,
                                            long next_batch) {
  if (hooks_.should_stop && hooks_.should_stop()) return StopReason::Interrupted;
  if (stop_.target_cost && result.best_cost <= *stop_.target_cost) return StopReason::TargetReached;
  if (generation_end && stop_.max_generations > 0 && result.generations >= stop_.max_generations)
    return StopReason::MaxGenerations;
  if (stop_.max_evaluations > 0 && result.evaluations + next_batch > stop_.max_evaluations)
    return StopReason::MaxEvaluations;
  if (generation_end && stop_.stagnation_generations > 0) {
    const double best = result.best_cost;
    if (!stagnation_ref_ || *stagnation_ref_ - best > stop_.stagnation_tolerance * std::abs(*stagnation_ref_)) {
      stagnation_ref_ = best;
      stagnation_ref_generation_ = result.generations;
    } else if (result.generations - stagnation_ref_generation_ >= stop_.stagnation_generations) {
      return StopReason::Stagnation;
    }
  }
  if (stop_.wall_seconds > 0.0 && elapsed_s() >= stop_.wall_seconds) return StopReason::WallClock;
  return std::nullopt;
}

void check_minimize_arguments(int dim, const std::optional<Eigen::VectorXd>& x0_unit,
                              const StopCriteria& stop) {
  if (auto err = stop.validate()) throw std::invalid_argument(*err);
  if (dim < 1) throw std::invalid_argument("minimize: dim = " + std::to_string(dim) + ": must be at least 1");
  if (x0_unit) {
    if (x0_unit->size() != dim) {
      throw std::invalid_argument("minimize: x0 has " + std::to_string(x0_unit->size()) +
                                  " coordinates, the problem " + std::to_string(dim));
    }
    for (Eigen::Index i = 0; i < dim; ++i) {
      const double v = (*x0_unit)[i];
      if (!(v >= 0.0 && v <= 1.0)) {
        std::ostringstream os;
        os << "minimize: x0[" << i << "] = " << v << ": must be in the unit cube [0, 1]";
        throw std::invalid_argument(os.str());
      }
    }
  }
}

}  // namespace quadtune
