#pragma once
// What a single-objective run (tune_run.hpp) and a Pareto run (pareto_run.hpp) set up alike:
// the back-end they evaluate on, the point the search starts from and the run's log.
#include <memory>

#include <Eigen/Core>
#include <spdlog/logger.h>

#include "tuner/evaluation/logged_objective.hpp"
#include "tuner/evaluation/replay_objective.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/jobs/tune_run.hpp"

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

}  // namespace quadtune
