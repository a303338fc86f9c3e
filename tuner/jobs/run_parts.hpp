#pragma once
// What a single-objective run (tune_run.hpp) and a Pareto run (pareto_run.hpp) set up alike:
// the back-end they evaluate on, the point the search starts from and the run's log.
#include <memory>

#include <Eigen/Core>
#include <spdlog/logger.h>

#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/run_directory.hpp"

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

}  // namespace quadtune
