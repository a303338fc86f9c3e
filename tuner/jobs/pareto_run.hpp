#pragma once
// Runs a Pareto job (objective.mode = "pareto", docs/pareto.md) to the end, with the same
// guarantees as a single-objective run (tune_run.hpp): evaluation through the seam, a
// checkpoint after every generation, resume by replay, the same run folder. Its outputs:
//   front.csv     one row per non-dominated point: index, the free gains, the objectives,
//                 the violation, feasible, and each constraint's measure (the largest over the
//                 point's runs)
//   front.json    the same with every gain of each point, the reference point and the knee
//                 (what `export RUN --point K|knee` reads)
//   front.svg     the front (2 objectives) or its pairs (3 or more), the base gains and the knee marked
//   history.csv   per generation: generation, evaluations, hypervolume, front_size, feasible,
//                 elapsed_s, then the reference point (ref_<objective>)
//   best.json     the knee point's gain set (what simulate --gains and export take by default)
//   summary.json, job.toml, tune.log, evaluations.log, checkpoint.json as a single-objective run's;
//   validation.json, validation.html  the held-out check of the knee against the base gains.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/gain_set.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/tune_run.hpp"
#include "tuner/pareto/pareto_optimizer.hpp"
#include "tuner/robust/validation_summary.hpp"

namespace quadtune {

/// One point of a finished front, in the job's terms.
struct FrontEntry {
  GainSet gains;              ///< every gain
  Eigen::VectorXd free;       ///< the free gains [parameter units]
  PointScore score;
  RunExtremes extremes;
  long evaluation = 0;        ///< when it was evaluated (1-based)
};

struct ParetoTuneResult {
  ParetoResult optimizer;
  std::filesystem::path out;
  std::vector<ObjectiveTerm> objectives;
  std::vector<FrontEntry> front;   ///< sorted by the first objective; empty when nothing was feasible
  std::optional<std::size_t> knee; ///< index into `front`
  double knee_cost = 0.0;          ///< the single-objective cost of best.json's point (its L aggregate)
  PointScore base_score;           ///< the base gains' score
  bool interrupted = false;
  bool finished = false;           ///< front files and best.json written
  long replayed_batches = 0;
  std::optional<ValidationSummary> validation;  ///< of the knee against the base gains
  std::optional<std::string> validation_error;
};

/// Values a Pareto run logs per point (EvaluationLog): m objectives, the violation, and the
/// three run extremes.
[[nodiscard]] inline std::size_t pareto_log_stride(std::size_t objectives) { return objectives + 4; }

/// `job.aggregate.mode` must be Pareto and `job.algorithm` a multi-objective entry.
ParetoTuneResult run_pareto_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o);

/// Either kind of job, for the callers that only need the counts (the service's worker, the
/// study): run_tuning_job, or run_pareto_job with its knee as the best point (its cost the
/// job's single-objective cost of the knee) and the front files written beside best.json.
TuneResult run_any_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o);

/// "front.json" of a finished Pareto run, as written; throws std::runtime_error naming the
/// file when it is missing or malformed.
nlohmann::json read_front_json(const std::filesystem::path& run_dir);

/// The gain set of point `point` of a Pareto run ("knee" or a 0-based index of front.json),
/// for export; throws std::runtime_error with what was expected.
GainSet front_point_gains(const std::filesystem::path& run_dir, const std::string& point);

}  // namespace quadtune
