#pragma once
// Monte-Carlo validation of a gain set on a held-out draw of a job's uncertainty
// (docs/jobs.md#validation): `runs` closed-loop runs from CaseSet::for_validation, in
// parallel, each written by its index, so the result is the same at any thread count.
//
// - failure: a run that diverged (non-finite state, tilt or position limit) or whose solver
//   failed, or that threw; its L is the divergence penalty and it is not a completed run;
// - the failure probability is reported with its one-sided 95 % Clopper-Pearson upper bound
//   (tuner/clopper_pearson.hpp);
// - median L, worst L and the histogram of L are over the completed runs;
// - the infeasible-sample fraction is the share of all scored samples, over all runs, whose
//   rotor speeds were outside [0, w_max] (docs/model.md);
// - the envelope of the position error: ||e_pos|| every `envelope_dt` seconds of each run,
//   and per time bin the median, 95th percentile and maximum over the runs still flying then.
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
#include "tuner/clopper_pearson.hpp"

namespace quadtune {

struct JobSpec;
class ValidationExecutor;

struct ValidationRunOptions {
  std::optional<std::size_t> runs;    ///< unset: the job's [validation] runs
  std::optional<std::uint64_t> seed;  ///< unset: validation_seed(job)
  int threads = 0;                    ///< 0: all cores; results do not depend on it
  bool record_envelope = true;        ///< keep ||e_pos|| on a decimated grid
  double envelope_dt = 0.1;           ///< [s] between envelope points (a multiple of the step)
  std::string gains_file;             ///< for the reproduction commands (empty: "GAINS")
  /// Called with (0, runs in all) before the first run, then with (runs done, runs in all) as
  /// runs finish, from the worker threads, one call at a time.
  std::function<void(std::size_t, std::size_t)> on_progress;
  /// Where the runs go: null runs them on this process's `threads`; the MPI back-end hands
  /// them to ranks (tuner/mpi_backend.hpp). Results do not depend on it.
  ValidationExecutor* executor = nullptr;
};

/// One run of the validation set.
struct ValidationRun {
  std::size_t run = 0;           ///< 1-based, as in the labels and --validation-run
  std::string label;
  std::size_t scenario = 0;      ///< index of the job scenario it is on
  RunStatus status = RunStatus::Completed;
  bool failed = false;           ///< diverged, solver failed or threw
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
  std::string controller;
  std::size_t runs = 0;
  std::uint64_t seed = 0;
  bool uncertainty = false;          ///< drawn from [uncertainty]; else the paper's perturbation
  std::vector<ValidationRun> run;    ///< by index
  std::vector<std::size_t> failures; ///< indices into run, in order
  FailureBound bound;                ///< one-sided 95 % Clopper-Pearson
  std::size_t completed = 0;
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
class ValidationPlan {
 public:
  /// Throws std::invalid_argument as validate_gains does.
  ValidationPlan(const JobSpec& job, const GainSet& gains, const ValidationRunOptions& options);
  ~ValidationPlan();
  ValidationPlan(const ValidationPlan&) = delete;
  ValidationPlan& operator=(const ValidationPlan&) = delete;

  [[nodiscard]] std::size_t runs() const;
  [[nodiscard]] std::uint64_t seed() const;
  [[nodiscard]] bool record_envelope() const;
  [[nodiscard]] double envelope_dt() const;
  [[nodiscard]] const GainSet& gains() const;
  [[nodiscard]] std::size_t batches() const;
  [[nodiscard]] const std::vector<std::size_t>& batch(std::size_t b) const;
  /// Runs batch b and writes records[i] for each of its runs i (records.size() == runs()).
  /// Never throws for a failing run; safe to call for different batches at once.
  void run_batch(std::size_t b, std::span<ValidationRunRecord> records) const;
  /// Every batch of [begin, end) on `threads` threads (0: all cores); `on_batch` is called
  /// after each, one call at a time.
  void run_batches(std::size_t begin, std::size_t end, int threads, std::span<ValidationRunRecord> records,
                   const std::function<void(std::size_t batch)>& on_batch = {}) const;
  /// The result from every run's record, in index order.
  [[nodiscard]] ValidationResult assemble(std::vector<ValidationRunRecord> records) const;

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

/// Equal-width bins between the smallest and largest value (one bin when they are equal),
/// ceil(sqrt(n)) of them, at most 30.
[[nodiscard]] ValidationHistogram histogram_of(const std::vector<double>& values);

/// The one command that rebuilds and simulates run `run` (1-based) of a validation set.
[[nodiscard]] std::string reproduce_command(const std::string& job_file,
                                            const std::string& gains_file, std::size_t run,
                                            std::size_t runs, std::uint64_t seed);

/// The summary best.json carries: runs, failures, failure_upper_95, median_L, worst_L,
/// infeasible_fraction, seed.
[[nodiscard]] nlohmann::json validation_summary_json(const ValidationResult& r);

/// validation.json: the summary, the definitions, failures with their reproduction commands,
/// the worst runs, the histogram, the envelope and every run.
[[nodiscard]] nlohmann::json validation_json(const ValidationResult& r);

/// validation.html: self-contained (inline SVG and CSS only).
[[nodiscard]] std::string validation_html(const ValidationResult& r);

/// A few lines for the terminal.
[[nodiscard]] std::string validation_text(const ValidationResult& r);

/// Writes validation.json and validation.html into `dir` (atomically each).
void write_validation(const std::filesystem::path& dir, const ValidationResult& r);

}  // namespace quadtune
