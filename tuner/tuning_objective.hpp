#pragma once
// The tuning problem of a job: the cost of a free-gain vector aggregates, over the job's
// scenario cases, each closed-loop run's objective (L, L_rms, or the divergence penalty);
// today the aggregate is the weighted mean.
//
// Per batch: each candidate's gains are mapped to the controller's vector and validated once
// (a Candidate); the candidates x cases pairs go to a SimulationBackend, which writes each
// outcome by index; the aggregate sums in case order. So neither the thread count nor the
// back-end can change a single bit of the output. Each case's SimSetup (and so its reference)
// is built once per job, not per run.
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/simulation.hpp"
#include "tuner/job.hpp"
#include "tuner/simulation_backend.hpp"

namespace quadtune {

class TuningObjective {
 public:
  /// On a ThreadBackend; threads = 0: all cores.
  TuningObjective(const JobSpec& job, int threads);
  TuningObjective(const JobSpec& job, std::unique_ptr<SimulationBackend> backend);
  ~TuningObjective();

  /// Costs of unit-cube points, one per point.
  void evaluate(const std::vector<Eigen::VectorXd>& unit_points, std::vector<double>& costs);

  /// The controller for a free-gain vector in parameter units (empty with the reason when the
  /// gains cannot build one).
  [[nodiscard]] Candidate candidate_at(const Eigen::VectorXd& params) const;

  /// Cost of one free-gain vector in parameter units (serial).
  [[nodiscard]] double cost_of_params(const Eigen::VectorXd& params) const;

  /// Each scenario's run summary for a free-gain vector in parameter units (serial).
  [[nodiscard]] std::vector<RunSummary> summaries_of_params(const Eigen::VectorXd& params) const;

  [[nodiscard]] const std::vector<ScenarioCase>& cases() const { return cases_; }
  [[nodiscard]] long simulations() const { return simulations_; }
  [[nodiscard]] long diverged() const { return diverged_; }
  [[nodiscard]] long failed() const { return failed_; }
  [[nodiscard]] int threads() const { return backend_->threads(); }

 private:
  double aggregate(std::span<const RunOutcome> outcomes) const;

  const JobSpec& job_;
  std::unique_ptr<SimulationBackend> backend_;
  std::vector<SimSetup> setups_;      ///< one per job scenario
  std::vector<ScenarioCase> cases_;   ///< point into setups_
  std::vector<double> weights_;
  double weight_sum_ = 0.0;
  Eigen::VectorXd base_values_;       ///< every gain, in the controller's order
  std::vector<Eigen::Index> free_slots_;  ///< where each free gain sits in base_values_
  long simulations_ = 0;
  long diverged_ = 0;
  long failed_ = 0;
  std::vector<Candidate> candidates_;
  std::vector<RunOutcome> outcomes_;
};

}  // namespace quadtune
