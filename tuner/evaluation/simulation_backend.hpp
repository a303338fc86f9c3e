#pragma once
// The evaluation seam (after pagmo's batch fitness evaluator): a batch is every pair of a
// candidate controller and a scenario case, and a back-end runs them all, writing each
// outcome by index: out[c * S + s] for candidate c and case s. How the pairs are spread
// (threads today; SIMD lanes and MPI ranks later) is the back-end's business and can never
// change a result. docs/architecture.md#the-evaluation-seam.
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "core/controllers/any_controller.hpp"
#include "core/plant_sample.hpp"
#include "core/simulation.hpp"
#include "core/sim_setup.hpp"
#include "tuner/evaluation/px4_case.hpp"

namespace quadtune {

struct JobSpec;

/// A candidate's controller, built and validated once for all its runs; empty when its gains
/// could not build one (then every run of it gets the failure penalty, `error` says why).
struct Candidate {
  std::optional<AnyController> controller;
  /// A px4 candidate's cascade, built from its parameters once (instead of `controller`).
  std::shared_ptr<const px4::CascadeSettings> px4;
  /// Its parameters, every one in px4::gain_set_names() order (what an MPI rank rebuilds it from).
  Eigen::VectorXd px4_values;
  std::string error;
  /// Set when the candidate is ruled out before simulation (a constraint): every run of it
  /// costs this and is not simulated.
  std::optional<double> fixed_cost;
};

/// One scenario of the objective as the simulation takes it. `setup` must outlive the batch.
struct ScenarioCase {
  const SimSetup* setup = nullptr;
  PlantSample sample;
  /// A px4 job's case (then `setup` only carries the divergence penalty's options).
  const Px4Case* px4 = nullptr;
};

/// What the aggregation needs of one run.
struct RunOutcome {
  double cost = 0.0;        ///< the run's objective, or a penalty; always finite
  bool diverged = false;    ///< the run diverged (its cost is the divergence penalty)
  bool failed = false;      ///< no usable cost: exception, NaN or no controller
  bool simulated = false;   ///< false for a candidate ruled out before simulation
  double infeasible_fraction = 0.0;  ///< samples outside the rotor range / samples
  double peak_current = 0.0;         ///< [A]
  double peak_tilt = 0.0;            ///< [rad]
  /// The run's L and its three unweighted terms (a Pareto job's objectives,
  /// docs/pareto.md); all zero for a run that was not simulated, diverged or failed.
  CostTerms terms;
};

/// The outcome of a finished run, through the one guard: never throws (a non-finite
/// objective becomes the failure penalty of `divergence`).
RunOutcome outcome_of(const RunSummary& r, const DivergenceOptions& divergence);

/// Runs one pair through the one guard: never throws.
RunOutcome run_pair(const Candidate& candidate, const ScenarioCase& scenario);

/// The run of one pair, summarised, for either kind of case (a paper setup or a px4 case);
/// throws std::invalid_argument when the candidate has no controller for it.
RunSummary simulate_pair(const Candidate& candidate, const ScenarioCase& scenario, SampleSink* sink = nullptr);

class SimulationBackend {
 public:
  virtual ~SimulationBackend();
  /// out.size() == candidates.size() * scenarios.size().
  virtual void run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
                   std::span<RunOutcome> out) = 0;
  /// The job the next batches' cases come from, and its text (what parse_job_text read). A
  /// back-end whose simulations run in other processes hands them the job here (MpiBackend);
  /// one in this process needs nothing. Called once per job, before its first batch.
  virtual void begin_job(const JobSpec& /*job*/, const std::string& /*job_text*/) {}
  /// Threads of this process that evaluate.
  [[nodiscard]] virtual int threads() const = 0;
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace quadtune
