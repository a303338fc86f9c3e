#pragma once
// Runs a tuning job to the end, overnight-safe: parallel evaluation (TuningObjective on a
// SimulationBackend), a checkpoint after every batch (configurable) and at every stop, resume
// by replay (ReplayObjective over a LoggedObjective), and the outputs a user collects in the
// morning, in its RunDirectory:
//   best.json     the tuned gain set (the schema `simulate --gains` reads) + job, seed, cost
//                 terms per scenario, stop reason, evaluations, software version
//   history.csv   per batch: batch, generation, evaluations, best so far, batch median, elapsed
//   summary.json  the whole run: job, optimizer, stop reason and sentence, timings, counts
//   job.toml      the job as it was submitted (a resume checks it did not change)
//   tune.log      a log (spdlog)
//   validation.json, validation.html   the held-out Monte-Carlo check of the best gains beside
//                 the base gains on the same draws
//                 ([validation] runs, default 200; 0: none; tuner/robust/validation.hpp)
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "core/gain_set.hpp"
#include "core/simulation.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/optimizers/optimizer.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/robust/validation_summary.hpp"

namespace quadtune {

class ValidationExecutor;


struct TuneProgress {
  long batch = 0;
  long generation = 0;
  long evaluations = 0;
  long planned_evaluations = 0;  ///< 0 when the budget is not in evaluations
  double best = 0.0;
  /// A Pareto run's (tuner/jobs/pareto_run.hpp), instead of `best`: the front's hypervolume and size.
  std::optional<double> hypervolume;
  long front_size = 0;
  double elapsed_s = 0.0;
  double evals_per_s = 0.0;      ///< live evaluations only
  double eta_s = -1.0;           ///< < 0 when unknown
  bool replaying = false;
  /// On the first report only (else empty): the cases that run outside the SIMD lanes, and
  /// why (tuner/evaluation/lane_coverage.hpp), for the progress to say before its first line.
  std::vector<std::string> outside_lanes;
};

struct TuneOptions {
  int threads = 0;                       ///< 0 = all cores
  bool resume = false;
  std::filesystem::path out;             ///< empty: the job's output
  std::function<bool()> should_stop;     ///< polled between batches (SIGINT/SIGTERM)
  std::function<void(const TuneProgress&)> on_progress;
  /// The closing validation's runs done of total (ValidationRunOptions::on_progress).
  std::function<void(std::size_t, std::size_t)> on_validation_progress;
  bool log_to_file = true;
  /// Where the batches' simulations run (not owned; null: a ThreadBackend on `threads`), and
  /// where the closing validation's runs go (null: this process's threads). The MPI session
  /// sets both (app/mpi_session.hpp); results do not depend on either.
  SimulationBackend* backend = nullptr;
  ValidationExecutor* validation_executor = nullptr;
};

struct TuneResult {
  OptimizerResult optimizer;
  std::filesystem::path out;
  GainSet best_gains;
  Eigen::VectorXd best_params;
  std::vector<RunSummary> best_runs;     ///< per case (scenario x draw), for the best gains
  std::vector<std::string> case_labels;  ///< per case
  std::vector<size_t> case_scenarios;    ///< per case: its job scenario
  double base_cost = 0.0;                ///< the objective at the base gains
  bool interrupted = false;
  bool finished = false;                 ///< best.json written
  /// The held-out validation of the best gains against the base (tuner/robust/validation_summary.hpp);
  /// none when the job asks for none ([validation] runs = 0) or it could not run.
  std::optional<ValidationSummary> validation;
  /// Why the validation could not run; none when it ran or was not asked for.
  std::optional<std::string> validation_error;
  long replayed_batches = 0;
  /// One line per constraint of the job: whether it binds at the best gains and how often it
  /// ruled candidates out (empty without [constraints]).
  std::vector<std::string> constraint_notes;
};

/// `job_text` is the job file's contents (copied to job.toml and compared on resume).
TuneResult run_tuning_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o);

/// The best.json document for a finished run.
nlohmann::json best_json(const JobSpec& job, const TuneResult& r);

}  // namespace quadtune
