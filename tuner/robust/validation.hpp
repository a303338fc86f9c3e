#pragma once
// Monte-Carlo validation of a gain set on a held-out draw of a job's uncertainty
// (docs/jobs.md#validation): `runs` closed-loop runs from CaseSet::for_validation, in
// parallel, each written by its index, so the result is the same at any thread count.
//
// - failure: a run that diverged (non-finite state, tilt or position limit), whose solver
//   failed or that threw, and also a run that flew to the end but broke a limit of
//   [validation]: more than max_infeasible_fraction of its samples with a rotor speed outside
//   [0, w_max] (a current the motors cannot give), or, for PC, Theorem 1's conditions broken
//   at its drawn true mass. Each failed run lists its reasons;
// - the failure probability is reported with its one-sided 95 % Clopper-Pearson upper bound
//   (tuner/robust/clopper_pearson.hpp) of all failures;
// - median L, worst L and the histogram of L are over the completed runs (those that flew to
//   the end, limits broken or not: their L is what the flight cost);
// - the infeasible-sample fraction is the share of all scored samples, over all runs, whose
//   rotor speeds were outside [0, w_max] (docs/model.md);
// - the envelope of the position error: ||e_pos|| every `envelope_dt` seconds of each run,
//   and per time bin the median, 95th percentile and maximum over the runs still flying then.
//
// A tuned set is validated together with its job's base gains on the same draws
// (validate_against_base: one pass of both sets' runs, mixed in the lanes), and the verdict of
// tuner/robust/validation_verdict.hpp compares them.
//
// Every failed run can be rebuilt alone: `quadtune simulate --job JOB --gains GAINS
// --validation-run I --validation-runs N --validation-seed S` (reproduce_command()).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <memory>
#include <span>

#include <nlohmann/json_fwd.hpp>

#include "core/gain_set.hpp"
#include "core/simulation.hpp"
#include "core/theorem1.hpp"
#include "tuner/robust/clopper_pearson.hpp"
#include "tuner/robust/validation_summary.hpp"  // ValidationLimits, ValidationSummary
#include "tuner/robust/validation_verdict.hpp"

namespace quadtune {

struct JobSpec;
class ValidationExecutor;

/// The job's limits: [validation] max_infeasible_fraction and theorem1 (on for PC unless
/// set false), Theorem 1 with the epsilons of [constraints].
[[nodiscard]] ValidationLimits validation_limits(const JobSpec& job);

struct ValidationRunOptions {
  std::optional<std::size_t> runs;    ///< unset: the job's [validation] runs
  std::optional<std::uint64_t> seed;  ///< unset: validation_seed(job)
  int threads = 0;                    ///< 0: all cores; results do not depend on it
  bool record_envelope = true;        ///< keep ||e_pos|| on a decimated grid
  double envelope_dt = 0.1;           ///< [s] between envelope points (a multiple of the step)
  std::string gains_file;             ///< for the reproduction commands (empty: "GAINS")
  /// Unset: the job's [validation] limits (validation_limits). Applied on the process that
  /// assembles the result, so it need not travel to MPI ranks.
  std::optional<ValidationLimits> limits;
  /// Called with (0, runs in all) before the first run, then with (runs done, runs in all) as
  /// runs finish, from the worker threads, one call at a time.
  std::function<void(std::size_t, std::size_t)> on_progress;
  /// Where the runs go: null runs them on this process's `threads`; the MPI back-end hands
  /// them to ranks (tuner/evaluation/mpi_backend.hpp). Results do not depend on it.
  ValidationExecutor* executor = nullptr;
};

/// Why a run failed.
struct ValidationFailureReason {
  std::string kind;  ///< one of validation_failure_kinds()
  std::string text;  ///< "infeasible current 38.2 % of the flight > limit 1 %"
};

/// One run of the validation set.
struct ValidationRun {
  std::size_t run = 0;           ///< 1-based, as in the labels and --validation-run
  std::string label;
  std::size_t scenario = 0;      ///< index of the job scenario it is on
  RunStatus status = RunStatus::Completed;
  bool completed = false;        ///< flew to the end: not diverged, solver fine, did not throw
  bool failed = false;           ///< some reason below (set when the result is assembled)
  std::vector<ValidationFailureReason> reasons;
  double mass = 0.0;             ///< the true mass it flew [kg] (Theorem 1 is checked at it)
  std::string error;             ///< the exception's text when the run threw
  std::string sentence;          ///< why it stopped, for people
  double L = 0.0;                ///< L(Ts), or the penalty when it failed
  double L_rms = 0.0;
  double objective = 0.0;
  double peak_current = 0.0;     ///< [A]
  double infeasible_fraction = 0.0;
  double t_end = 0.0;            ///< [s]
};

struct ValidationHistogram {
  std::vector<double> edges;     ///< bins + 1 edges
  std::vector<std::size_t> counts;
};

struct ValidationEnvelope {
  double dt = 0.0;
  std::vector<double> t, median, p95, max;
  std::vector<std::size_t> runs;  ///< runs with a point at t (still flying)
};

struct ValidationResult {
  std::string job;
  std::string job_file;
  std::string gains_file;
  bool paper_gains = false;          ///< the paper's gains: reproduced without --gains
  std::string controller;
  std::size_t runs = 0;
  std::uint64_t seed = 0;
  bool uncertainty = false;          ///< drawn from [uncertainty]; else the paper's perturbation
  ValidationLimits limits;
  std::vector<ValidationRun> run;    ///< by index
  std::vector<std::size_t> failures; ///< indices into run, in order (any reason)
  FailureBound bound;                ///< one-sided 95 % Clopper-Pearson, of `failures`
  std::size_t completed = 0;         ///< runs that flew to the end
  std::optional<double> median_L;    ///< over completed runs (none when every run failed)
  std::optional<double> worst_L;
  double infeasible_fraction = 0.0;
  ValidationHistogram histogram;
  ValidationEnvelope envelope;       ///< empty unless recorded
  std::vector<std::size_t> worst;    ///< up to 5 indices, highest objective first
};

/// What one run gives back: the unit a batch fills and an MPI rank sends back.
struct ValidationRunRecord {
  ValidationRun run;
  std::vector<double> trace;  ///< ||e_pos|| every envelope_dt (empty unless recorded)
  long samples = 0;
  long infeasible = 0;
};

/// The runs of one validation, split into batches (runs of one setup, up to eight to a batch
/// for the lanes, in index order). Built from the same job, gains and options it is the same
/// in every process, so any process can run any batch; assemble() then reads the records in
/// index order, so the result does not depend on where or when a batch ran.
///
/// With the base, the plan holds two sets of runs on the same draws: record i < runs() is run
/// i + 1 of the gains, record runs() + i the same run of the job's base gains. Both sets share
/// the batches of a setup (a lane takes any controller), so the pair costs one pass.
class ValidationPlan {
 public:
  /// Throws std::invalid_argument as validate_gains does.
  ValidationPlan(const JobSpec& job, const GainSet& gains, const ValidationRunOptions& options,
                 bool with_base = false);
  ~ValidationPlan();
  ValidationPlan(const ValidationPlan&) = delete;
  ValidationPlan& operator=(const ValidationPlan&) = delete;

  /// Runs of one gain set.
  [[nodiscard]] std::size_t runs() const;
  /// 1, or 2 with the base.
  [[nodiscard]] std::size_t sets() const;
  [[nodiscard]] bool with_base() const;
  /// Records to fill: sets() x runs().
  [[nodiscard]] std::size_t records() const;
  [[nodiscard]] std::uint64_t seed() const;
  [[nodiscard]] bool record_envelope() const;
  [[nodiscard]] double envelope_dt() const;
  [[nodiscard]] const GainSet& gains() const;
  [[nodiscard]] std::size_t batches() const;
  /// Indices of records.
  [[nodiscard]] const std::vector<std::size_t>& batch(std::size_t b) const;
  /// Runs batch b and writes records[i] for each of its records i (records.size() ==
  /// records()). Never throws for a failing run; safe to call for different batches at once.
  void run_batch(std::size_t b, std::span<ValidationRunRecord> records) const;
  /// Every batch of [begin, end) on `threads` threads (0: all cores); `on_batch` is called
  /// after each, one call at a time.
  void run_batches(std::size_t begin, std::size_t end, int threads, std::span<ValidationRunRecord> records,
                   const std::function<void(std::size_t batch)>& on_batch = {}) const;
  /// One result per set (the gains, then the base) from every record, in index order; the
  /// limits of the job decide which completed runs fail.
  [[nodiscard]] std::vector<ValidationResult> assemble(std::vector<ValidationRunRecord> records) const;

 private:
  struct State;
  std::unique_ptr<State> st_;
};

/// Spreads a plan's batches (ValidationRunOptions::executor).
class ValidationExecutor {
 public:
  virtual ~ValidationExecutor();
  /// As SimulationBackend::begin_job: the job the next plans are of, before the first.
  virtual void begin_job(const JobSpec& /*job*/, const std::string& /*job_text*/) {}
  /// Fills every record (records.size() == plan.runs()); calls on_batch(b) once per batch b
  /// as it finishes, one call at a time, on the calling thread or a worker thread.
  virtual void run(const ValidationPlan& plan, std::span<ValidationRunRecord> records,
                   const std::function<void(std::size_t batch)>& on_batch) = 0;
};

/// The seed a job's validation uses by default: [validation] seed, else the uncertainty
/// seed + 1 (never the tuning draws).
[[nodiscard]] std::uint64_t validation_seed(const JobSpec& job);

/// Throws std::invalid_argument when runs < 1, the gains are for another controller than the
/// job's, or they cannot build a controller.
[[nodiscard]] ValidationResult validate_gains(const JobSpec& job, const GainSet& gains,
                                              const ValidationRunOptions& options = {});

/// A validation of a gain set beside the job's base gains on the same draws.
struct ValidationComparison {
  ValidationResult gains;
  /// The base gains' result; none when the gains are the base gains themselves (then
  /// `same_as_base`) or when only one set was validated.
  std::optional<ValidationResult> base;
  bool same_as_base = false;
  std::string subject = "the gains";  ///< how the verdict's sentences name the set
};

/// validate_gains for `gains` and the job's base gains in one pass of both sets' runs (the
/// gains equal to the base: one set, `same_as_base`). The base's reproduction commands name
/// job.base_gains_source. Throws as validate_gains.
[[nodiscard]] ValidationComparison validate_against_base(const JobSpec& job, const GainSet& gains,
                                                         const ValidationRunOptions& options = {},
                                                         std::string subject = "the gains");

/// The figures and verdict of a validation (tuner/robust/validation_verdict.hpp).
[[nodiscard]] ValidationFigures figures_of(const ValidationResult& r);
[[nodiscard]] ValidationVerdict verdict_of(const ValidationComparison& c);

/// Equal-width bins between the smallest and largest value (one bin when they are equal),
/// ceil(sqrt(n)) of them, at most 30.
[[nodiscard]] ValidationHistogram histogram_of(const std::vector<double>& values);

/// The one command that rebuilds and simulates run `run` (1-based) of a validation set.
[[nodiscard]] std::string reproduce_command(const std::string& job_file,
                                            const std::string& gains_file, std::size_t run,
                                            std::size_t runs, std::uint64_t seed);
/// The same for run `run` of a result (the paper's gains: without --gains, simulate's default).
[[nodiscard]] std::string reproduce_command(const ValidationResult& r, std::size_t run);

/// The summary best.json carries and validation.json begins with
/// (tuner/robust/validation_summary.hpp; to_json writes it): the verdict of the gains against
/// the base, the seed, the limits and the base's gains file.
[[nodiscard]] ValidationSummary validation_summary(const ValidationComparison& c);
[[nodiscard]] ValidationSummary validation_summary(const ValidationResult& r);

/// validation.json: the summary, the definitions, failures with their reasons and
/// reproduction commands, the worst runs, the histogram, the envelope and every run; `base`
/// holds the base gains' figures, failures and worst runs.
[[nodiscard]] nlohmann::json validation_json(const ValidationComparison& c);
[[nodiscard]] nlohmann::json validation_json(const ValidationResult& r);

/// validation.html: self-contained (inline SVG and CSS only); the verdict first, both sets
/// side by side.
[[nodiscard]] std::string validation_html(const ValidationComparison& c);
[[nodiscard]] std::string validation_html(const ValidationResult& r);

/// A few lines for the terminal, the verdict first.
[[nodiscard]] std::string validation_text(const ValidationComparison& c);
[[nodiscard]] std::string validation_text(const ValidationResult& r);

/// Writes validation.json and validation.html into `dir` (atomically each).
void write_validation(const std::filesystem::path& dir, const ValidationComparison& c);
void write_validation(const std::filesystem::path& dir, const ValidationResult& r);

}  // namespace quadtune
