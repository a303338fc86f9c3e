#pragma once
// The tuning problem of a job: the cost of a free-gain vector is the weighted mean, over the
// job's scenarios, of each closed-loop run's objective (L, L_rms, or the divergence penalty).
// A batch of candidates is evaluated as candidates x scenarios simulations in parallel; each
// result is written by index and the means are summed in scenario order, so the thread count
// cannot change a single bit of the output.
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/simulation.hpp"
#include "tuner/job.hpp"

namespace quadtune {

class TuningObjective {
 public:
  /// threads = 0: all cores.
  TuningObjective(const JobSpec& job, int threads);
  ~TuningObjective();

  /// Costs of unit-cube points, one per point.
  void evaluate(const std::vector<Eigen::VectorXd>& unit_points, std::vector<double>& costs);

  /// Cost of one free-gain vector in parameter units (serial).
  double cost_of_params(const Eigen::VectorXd& params) const;

  /// Each scenario's run summary for a free-gain vector in parameter units (serial).
  std::vector<RunSummary> summaries_of_params(const Eigen::VectorXd& params) const;

  long simulations() const { return simulations_; }
  long diverged() const { return diverged_; }
  int threads() const { return threads_; }

 private:
  double run_one(const GainSet& gains, size_t scenario, bool* diverged) const;

  const JobSpec& job_;
  int threads_;
  struct Arena;
  std::unique_ptr<Arena> arena_;
  double weight_sum_ = 0.0;
  long simulations_ = 0;
  long diverged_ = 0;
  std::vector<double> scratch_;
  std::vector<char> diverged_scratch_;
  std::vector<GainSet> gains_scratch_;
};

}  // namespace quadtune
