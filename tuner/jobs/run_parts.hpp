#pragma once
// What a single-objective run (tune_run.hpp) and a Pareto run (pareto_run.hpp) set up alike:
// the back-end they evaluate on, the point the search starts from and the run's log.
#include <memory>

#include <Eigen/Core>
#include <spdlog/logger.h>

#include "tuner/evaluation/logged_objective.hpp"
#include "tuner/evaluation/replay_objective.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/jobs/tune_run.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"

namespace quadtune {

/// A back-end the caller owns, lent to an objective for one run.
class LentBackend final : public SimulationBackend {
 public:
  explicit LentBackend(SimulationBackend& b) : b_(b) {}
  void run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
           std::span<RunOutcome> out) override {
    b_.run(candidates, scenarios, out);
  }
  [[nodiscard]] int threads() const override { return b_.threads(); }
  [[nodiscard]] const char* name() const override { return b_.name(); }

 private:
  SimulationBackend& b_;
};

/// The base gains in the unit cube: where a search starts (cuckoo search: nest 0; local
/// methods: the start point; NSGA-II: member 0), clipped into the box when the job's bounds
/// exclude them.
[[nodiscard]] Eigen::VectorXd start_point(const JobSpec& job);

/// tune.log in the run's folder (or nowhere), flushed at every info line.
[[nodiscard]] std::shared_ptr<spdlog::logger> make_run_log(const RunDirectory& dir, bool to_file);

/// The progress report after the run's `batch`-th record: the counts given, the clock and
/// replay state from `replay`, the live rate from `logged`, and the ETA from the planned
/// evaluations (or what is left of a wall-clock budget). The caller adds its score.
[[nodiscard]] TuneProgress progress_after(long batch, long generation, long evaluations, long planned,
                                          const ReplayObjective& replay, const LoggedObjective& logged,
                                          const StopCriteria& budget);

/// The job's optimizer options as a run uses them: its seed, and auto's `batch = -1` made
/// concrete for `cases_per_evaluation` (resolve_auto_batch). The tuning run and the dry run
/// both use it, so the dry run shows the phases the run will have.
[[nodiscard]] OptimizerOptions optimizer_options_for(const JobSpec& job, std::size_t cases_per_evaluation);

/// The fields every run's summary.json starts with, single-objective or Pareto: the software,
/// the job, its controller, the algorithm, the seed and the threads.
[[nodiscard]] nlohmann::json summary_head(const JobSpec& job, const std::string& algorithm, int threads);

/// The session's counts in summary.json: simulations (diverged, failed), wall time and rate.
void add_session_counts(nlohmann::json& summary, const TuningObjective& objective, const LoggedObjective& logged);

/// The run's counts and how it stopped (an OptimizerResult or a ParetoResult: both have
/// evaluations, generations, reason and message, and a stop_reason_sentence).
template <class Result>
void add_run_counts(nlohmann::json& summary, const Result& r, long replayed_batches, const StopCriteria& budget) {
  summary["evaluations"] = r.evaluations;
  summary["generations"] = r.generations;
  summary["replayed_batches"] = replayed_batches;
  summary["stop_reason"] = stop_reason_name(r.reason);
  summary["stop_sentence"] = stop_reason_sentence(r, budget);
  summary["message"] = r.message;
}

}  // namespace quadtune
