#pragma once
// A tuning job as a job file (TOML) describes it: vehicle, controller and which gains are
// free, task, scenarios, cost, optimizer, budget, seed, output. docs/jobs.md documents every
// key; parse_job_file() checks all of them before anything runs, and its errors name the file,
// the line, the key and what was expected.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "tuner/robust/constraints.hpp"
#include "tuner/jobs/job_error.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/robust/robust_aggregate.hpp"
#include "tuner/optimizers/search_space.hpp"
#include "tuner/optimizers/stop_criteria.hpp"
#include "tuner/robust/uncertainty_set.hpp"
#include "tuner/jobs/px4_job.hpp"

namespace quadtune {

/// One scenario of the objective; the objective is the weighted mean of their costs.
struct JobScenario {
  std::string label;   ///< e.g. "perturbed seed 3"
  Scenario scenario;
  double weight = 1.0;
};

struct JobSpec {
  std::filesystem::path file;     ///< where it was read from (for messages)
  std::filesystem::path base_dir; ///< what its relative paths were resolved against
  std::string name;
  std::uint64_t seed = 1;         ///< optimizer seed
  std::filesystem::path output;   ///< output directory

  ControllerKind controller = ControllerKind::PC;
  GainSet base_gains;             ///< every gain; the free ones start here
  std::string base_gains_source;  ///< "paper" or the file it came from
  SearchSpace space;              ///< the free gains and their bounds

  std::vector<JobScenario> scenarios;
  /// A px4 job's airframe and scenarios (controller = px4). Its `scenarios` above then hold one
  /// default entry per px4 scenario, with the same label and weight, that only carries the
  /// divergence penalty's options: indices into either list are the same scenario.
  std::optional<Px4Job> px4;
  UncertaintySet uncertainty;     ///< [uncertainty]: crossed with the scenarios (empty: none)
  AggregateOptions aggregate;     ///< [objective]: how a candidate's case costs become one
  ConstraintOptions constraints;  ///< [constraints]
  ValidationOptions validation;   ///< [validation]: the held-out check after tuning

  std::string algorithm = "auto";  ///< canonical name of an optimizer_registry() entry
  OptimizerOptions optimizer;      ///< its options as [optimizer] set them (seed: see `seed`)
  StopCriteria budget;
  /// When checkpoints are written (tuner/evaluation/checkpoint_schedule.hpp); a stop always
  /// checkpoints.
  double checkpoint_seconds = 2.0;  ///< seconds between checkpoints; 0: after every batch
  long checkpoint_every = 0;        ///< also after this many batches; 0: by time alone

  /// The full gain vector for a point of the search space (free gains replaced).
  GainSet gains_at(const Eigen::VectorXd& free_params) const;
};

/// The search space [controller] gives without [controller.bounds]: each free gain (in the
/// order given) in [g0 / bounds_factor, bounds_factor g0] around its base value g0 on `scale`;
/// a gain whose base value is <= 0 has no log neighbourhood and gets [0, 1], linear. The job
/// reader and the writer (tuner/jobs/job_writer.hpp) share it, so that what a file leaves out
/// means the same to both.
SearchSpace default_search_space(const GainSet& base, const std::vector<std::string>& free,
                                 double bounds_factor, Scale scale);
/// [controller.bounds] for free gain `i`: its bounds replaced; a lower bound <= 0 makes a
/// log-scaled gain linear.
void set_gain_bounds(SearchSpace& space, std::size_t i, double lower, double upper);

/// The value a relative [uncertainty] distribution of `target` is relative to in a job whose
/// scenarios start from `base`: its [vehicle] value, the noise variance, or 0 (wind, effects).
double uncertainty_nominal(const UncertainTarget& target, const Scenario& base);
/// An [uncertainty] entry as the job reader builds it from `key = { ... }`: `options` with
/// its key path, the target's positivity and the nominal value filled in (an absolute normal
/// keeps `mean` when given). Throws std::invalid_argument for a key that is not a target, or
/// for options that validate() refuses.
UncertainParameter uncertain_parameter(std::string_view key, DistributionOptions options,
                                       const Scenario& base, std::optional<double> mean = {});

/// A job file as read once from disk: its checked contents and its exact text (which a run
/// copies to job.toml and the service stores at submit).
struct JobFile {
  JobSpec spec;
  std::string text;
};

/// Reads and checks a job file; relative paths inside it are relative to its folder.
JobFile load_job_file(const std::filesystem::path& file);
JobSpec parse_job_file(const std::filesystem::path& file);

/// The files a job refers to (its base_gains file), as text, by the path the job resolves
/// (JobSpec::base_gains_source): an MPI rank parses the job with the contents rank 0 read, so
/// it needs no access to those files (app/mpi_session.hpp).
using ReferencedFiles = std::map<std::string, std::string>;

/// The same from text already read (the service stores the job's text at submit);
/// `origin` names it in messages, `base_dir` resolves relative paths. With `referenced`, a
/// file the job refers to is taken from it, never read from disk.
JobSpec parse_job_text(const std::string& text, const std::string& origin,
                       const std::filesystem::path& base_dir,
                       const ReferencedFiles* referenced = nullptr);

}  // namespace quadtune
