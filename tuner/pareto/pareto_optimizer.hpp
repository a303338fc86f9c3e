#pragma once
// The interface of a multi-objective optimizer (NSGA-II today). Like Optimizer
// (tuner/optimizers/optimizer.hpp) it knows nothing of quadrotors: it minimises m objectives
// over the unit cube [0, 1]^dim, and a point may be infeasible by some amount (its
// constraint violation). It returns the non-dominated set it found instead of one best point.
//
// Domination is Deb's constrained domination (Deb, Pratap, Agarwal & Meyarivan, "A fast and
// elitist multiobjective genetic algorithm: NSGA-II", IEEE TEVC 6(2), 2002, section VI):
// a dominates b when
//   - a is feasible (violation 0) and b is not, or
//   - both are infeasible and a's violation is smaller, or
//   - both are feasible and a is no worse in every objective and better in at least one.
// NaN objectives or violations count as +infinity.
//
// Determinism and replay are those of Optimizer: the points asked for are a function of the
// seed and of the scores given back, so a run resumes by replaying its logged batches.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tuner/optimizers/optimizer.hpp"
#include "tuner/optimizers/stop_criteria.hpp"

namespace quadtune {

/// What one point scores: its m objectives (lower is better) and its constraint violation
/// (0 = feasible, > 0 = how far from it).
struct PointScore {
  std::vector<double> objectives;
  double violation = 0.0;

  [[nodiscard]] bool feasible() const { return violation == 0.0; }
};

/// Deb's constrained domination (above): true when `a` dominates `b`.
[[nodiscard]] bool constrained_dominates(const PointScore& a, const PointScore& b);

/// Scores of a whole batch at once (a population), like BatchObjective; `scores` arrives sized
/// like `unit_points`, each with `objectives` sized m. Throwing fails the run.
using ScoreObjective =
    std::function<void(const std::vector<Eigen::VectorXd>& unit_points, std::vector<PointScore>& scores)>;

/// A point of a front: where it is (unit cube), what it scored and when it was evaluated.
struct FrontPoint {
  Eigen::VectorXd unit;
  PointScore score;
  long evaluation = 0;  ///< 1-based index of its evaluation in the run (ties and provenance)
};

/// One line of a multi-objective run's history: one per generation.
struct ParetoRecord {
  long generation = 0;      ///< 0 = the initial population
  long evaluations = 0;     ///< so far, this generation included
  double hypervolume = 0.0; ///< of the feasible non-dominated set so far, against the reference point
  long front_size = 0;      ///< points in that set
  long feasible = 0;        ///< feasible points in this generation's batch
  double elapsed_s = 0.0;   ///< [s] (the one non-reproducible field)
};

struct ParetoResult {
  /// The feasible non-dominated points found (every evaluated point counts, not only the last
  /// population), sorted by the first objective, then the second, ...; duplicates (equal
  /// objectives) keep the earliest evaluation. Empty when no point was feasible: then
  /// `least_infeasible` holds the point of smallest violation.
  std::vector<FrontPoint> front;
  std::optional<FrontPoint> least_infeasible;
  std::vector<double> reference;  ///< the hypervolume's reference point (m values)
  long evaluations = 0;
  long generations = 0;           ///< completed generations
  StopReason reason = StopReason::Failed;
  std::string message;
  double elapsed_s = 0.0;
  std::vector<ParetoRecord> history;
};

struct ParetoHooks {
  /// After each generation's record. `so_far` has the front, counts and history up to now.
  std::function<void(const ParetoRecord&, const ParetoResult& so_far)> on_generation;
  /// Polled after each batch; true ends the run as StopReason::Interrupted.
  std::function<bool()> should_stop;
};

class ParetoOptimizer {
 public:
  virtual ~ParetoOptimizer();
  [[nodiscard]] virtual std::string name() const = 0;
  /// Minimises the `objectives` (m >= 2) objectives over [0, 1]^dim. x0_unit, when given, is
  /// one member of the initial population (tuning: the base gains). `reference`, when given
  /// (m values), is the hypervolume's reference point; otherwise the optimizer fixes it after the
  /// initial population by pareto_default_reference() and reports it. Only max_evaluations,
  /// max_generations, wall_seconds and should_stop end a run (target and stagnation are
  /// single-objective rules: the job reader refuses them). Throws std::invalid_argument for a
  /// bad set-up; failures during the run are reported in the result.
  [[nodiscard]] virtual ParetoResult minimize(const ScoreObjective& objective, int dim, int objectives,
                                              const std::optional<Eigen::VectorXd>& x0_unit,
                                              const std::optional<std::vector<double>>& reference,
                                              const StopCriteria& stop, const ParetoHooks& hooks) = 0;
};

/// The reference point a run fixes when none is given: from the feasible points of `scores`
/// (all of them when none is feasible), per objective nadir + 0.1 (nadir - ideal), and
/// nadir + 0.1 max(|nadir|, 1) where nadir = ideal. Every point of the initial population
/// then counts, and a later point counts once it is no worse than that nadir by 10 % of the range.
[[nodiscard]] std::vector<double> pareto_default_reference(std::span<const PointScore> scores);

/// Indices of the non-dominated points of `scores` under constrained domination
/// (feasible ones only when any is feasible), in index order.
[[nodiscard]] std::vector<std::size_t> nondominated(std::span<const PointScore> scores);

/// Call only inside a catch block: marks `result` failed, with the exception being handled
/// named as thrown by `stage` ("the objective", "the on_generation hook") after the
/// evaluations so far: the wording of fail_with_current_exception (optimizer.hpp).
void fail_with_current_exception(ParetoResult& result, const char* stage);

/// "the evaluation budget of 3000 was used (2900 evaluations)" and the like: the sentences of
/// stop_reason_sentence (optimizer.hpp) for a multi-objective run.
[[nodiscard]] std::string stop_reason_sentence(const ParetoResult& result, const StopCriteria& stop);

}  // namespace quadtune
