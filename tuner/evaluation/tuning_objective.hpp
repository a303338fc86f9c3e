#pragma once
// The tuning problem of a job: the cost of a free-gain vector aggregates, over the job's
// scenario cases (each [[scenarios]] entry x the uncertainty set's draws), each closed-loop
// run's objective (L or L_rms) with the job's aggregate (weighted mean, worst, CVaR, mean +
// kappa std). A candidate that diverges (or fails, or breaks a run limit) in any case costs
// the largest such penalty instead; one that violates Theorem 1 under `theorem1 = true` is not
// simulated (tuner/robust/constraints.hpp). docs/jobs.md#objective.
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
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/pareto/pareto_optimizer.hpp"

namespace quadtune {

/// The largest of each constraint's measure over a candidate's runs (front.csv's columns).
struct RunExtremes {
  double infeasible_fraction = 0.0;
  double peak_current = 0.0;  ///< [A]
  double peak_tilt = 0.0;     ///< [rad]
};

class TuningObjective {
 public:
  /// On a ThreadBackend; threads = 0: all cores.
  TuningObjective(const JobSpec& job, int threads);
  TuningObjective(const JobSpec& job, std::unique_ptr<SimulationBackend> backend);
  ~TuningObjective();

  /// Costs of unit-cube points, one per point.
  void evaluate(const std::vector<Eigen::VectorXd>& unit_points, std::vector<double>& costs);
  /// A Pareto job's scores of unit-cube points (score()), and when asked each point's
  /// extremes over its runs.
  void evaluate_scores(const std::vector<Eigen::VectorXd>& unit_points, std::vector<PointScore>& scores,
                       std::vector<RunExtremes>* extremes = nullptr);

  /// The controller for a free-gain vector in parameter units (empty with the reason when the
  /// gains cannot build one).
  [[nodiscard]] Candidate candidate_at(const Eigen::VectorXd& params) const;

  /// Cost of one free-gain vector in parameter units (serial).
  [[nodiscard]] double cost_of_params(const Eigen::VectorXd& params) const;

  /// Each scenario's run summary for a free-gain vector in parameter units (serial).
  [[nodiscard]] std::vector<RunSummary> summaries_of_params(const Eigen::VectorXd& params) const;

  [[nodiscard]] const CaseSet& case_set() const { return cases_; }
  [[nodiscard]] const std::vector<ScenarioCase>& cases() const { return cases_.cases(); }
  /// The candidate's cost from its outcomes, one per case in case order.
  [[nodiscard]] double combine(std::span<const RunOutcome> outcomes) const;
  /// Its Pareto score from the same outcomes: each of the job's objectives aggregated over the
  /// cases as combine() aggregates costs; a candidate combine() would penalise is infeasible,
  /// its violation that penalty (docs/pareto.md#constraints).
  [[nodiscard]] PointScore score(std::span<const RunOutcome> outcomes) const;
  /// The penalty of a candidate with a run that diverged, failed or broke a limit (the largest
  /// such); none when every run counts.
  [[nodiscard]] std::optional<double> ruled_out_cost(std::span<const RunOutcome> outcomes) const;
  [[nodiscard]] static RunExtremes extremes(std::span<const RunOutcome> outcomes);
  /// Summed relative violation of Theorem 1 at the nominal mass, every sampled mass and the
  /// ends of the uncertainty set's mass range (PC only).
  [[nodiscard]] double theorem1_violation_of(const PcGains& gains) const;

  [[nodiscard]] long simulations() const { return simulations_; }
  [[nodiscard]] long diverged() const { return diverged_; }
  [[nodiscard]] long failed() const { return failed_; }
  [[nodiscard]] long theorem1_rejected() const { return theorem1_rejected_; }
  [[nodiscard]] long limit_penalised() const { return limit_penalised_; }
  [[nodiscard]] int threads() const { return backend_->threads(); }

 private:
  const JobSpec& job_;
  std::unique_ptr<SimulationBackend> backend_;
  CaseSet cases_;
  std::vector<double> masses_;        ///< Theorem 1 is checked at each (nominal, drawn, range ends)
  double weight_sum_ = 0.0;
  Eigen::VectorXd base_values_;       ///< every gain, in the controller's order
  std::vector<Eigen::Index> free_slots_;  ///< where each free gain sits in base_values_
  /// The job's aggregate of per-case values, in case order.
  [[nodiscard]] double aggregate_cases(std::span<const double> costs) const;
  /// Builds the batch's candidates and runs every pair into outcomes_, counting.
  void run_batch(const std::vector<Eigen::VectorXd>& unit_points);

  long simulations_ = 0;
  long diverged_ = 0;
  long failed_ = 0;
  long theorem1_rejected_ = 0;
  long limit_penalised_ = 0;
  std::vector<Candidate> candidates_;
  std::vector<RunOutcome> outcomes_;
};

}  // namespace quadtune
