#pragma once
// The durable queue of the overnight service: one SQLite file (WAL mode) that any number of
// worker processes share. A job is an opaque TOML text here; the store only tracks who runs
// it, how far it got and how it ended. See docs/service.md.
//
// Ownership of a running job is a lease: claim_next gives the job to one worker until
// lease_expires_at, the worker extends it with renew_lease (its heartbeat), and a job whose
// lease has run out is taken back by the next claim_next. Every call that changes anything
// is one BEGIN IMMEDIATE transaction, so two workers can never claim the same job and a crash
// at any point leaves either the old or the new state, never a lost job.
//
// A worker's calls on a job it no longer owns (its lease expired and the job was re-queued,
// cancelled or claimed by someone else) are refused: they return false and change nothing.
// Ownership is (status = running, worker_id), so worker ids must be unique per worker
// process and run (e.g. "<host>:<pid>:<start time>").
//
// One JobStore is one connection: use it from one thread at a time, and open a new one after
// fork().
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "service/sqlite_db.hpp"

namespace quadtune {

/// A failure of the store, as a sentence that starts with the file's path.
struct JobStoreError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Another process held the store's write lock for longer than the busy timeout:
/// "<path>: the job store is locked by another process; try again". Nothing was changed.
struct JobStoreLocked : JobStoreError {
  using JobStoreError::JobStoreError;
};

enum class JobStatus { Queued, Running, Done, Failed, Cancelled };

/// "queued", "running", "done", "failed", "cancelled" (also how the store spells them).
[[nodiscard]] std::string_view job_status_name(JobStatus status);
/// The inverse of job_status_name; nullopt for any other text.
[[nodiscard]] std::optional<JobStatus> parse_job_status(std::string_view name);
/// Done, Failed and Cancelled: nothing happens to the job any more.
[[nodiscard]] bool is_terminal(JobStatus status);

struct JobRecord {
  std::int64_t id = 0;
  std::string name;
  std::string job_toml;  ///< the job file's text, as submitted
  JobStatus status = JobStatus::Queued;
  int priority = 0;             ///< higher runs first
  double created_at = 0.0;      ///< unix time [s]
  double started_at = 0.0;      ///< unix time of the latest claim [s]; 0 = never started
  double finished_at = 0.0;     ///< unix time [s]; 0 = not finished
  int attempts = 0;  ///< claims so far, the current one included; a clean requeue gives one back
  long progress_evaluations = 0;  ///< cost evaluations reported by the current run
  std::optional<double> best_cost;  ///< best cost reported by the current run
  double progress_updated_at = 0.0;  ///< unix time of the latest progress report [s]
  std::string result_dir;
  std::string error;     ///< why it failed, or the latest lease expiry; "" otherwise
  std::string worker_id;  ///< the current (running) or last worker
  double lease_expires_at = 0.0;  ///< unix time [s]; 0 when not running
  bool cancel_requested = false;
  std::string job_file;  ///< absolute path of the submitted file ("" if not given); for messages
  std::string base_dir;  ///< folder that relative paths in job_toml are resolved against
  long planned_evaluations = 0;  ///< as reported by the current run; 0 = unknown
  std::optional<double> eta_s;   ///< remaining time at progress_updated_at [s]; nullopt = unknown
};

/// Where a submitted job's text came from: the worker parses the stored text as if it were
/// still that file (relative paths such as base_gains resolve against base_dir).
struct JobSource {
  std::string file;      ///< absolute path of the job file
  std::string base_dir;  ///< absolute folder of the job file
};

/// One progress report of a running job (update_progress).
struct JobProgressReport {
  long evaluations = 0;
  std::optional<double> best_cost;
  long planned_evaluations = 0;  ///< 0 = unknown
  std::optional<double> eta_s;   ///< [s]; nullopt = unknown
};

/// A query of the queue for the dashboard: one page of jobs, optionally of one status.
struct JobQuery {
  std::optional<JobStatus> status;  ///< nullopt = every status
  long offset = 0;                  ///< jobs skipped (by id, newest first)
  long limit = 50;                  ///< at most this many
};

/// One page of jobs (without their job text), and how many there are in all.
struct JobPage {
  std::vector<JobRecord> jobs;  ///< newest first; job_toml left empty
  long total = 0;               ///< jobs matching the query's status, over every page
  std::array<long, 5> counts{};  ///< jobs per status (indexed by JobStatus), whole store
};

/// A study report registered in the store (`reproduce --state DIR`), served by the dashboard
/// by id so that no URL names a file.
struct ReportRecord {
  std::int64_t id = 0;
  std::string title;
  std::string path;  ///< absolute path of its report.html
  double created_at = 0.0;  ///< unix time [s]
};

struct JobStoreOptions {
  int max_attempts = 3;  ///< claims whose lease may expire before the job is failed
  int busy_timeout_ms = 5000;  ///< wait for another process's lock before JobStoreLocked [ms]
  /// Unix time [s]; empty = the system clock. Tests inject their own.
  std::function<double()> clock;

  /// Empty when valid; otherwise e.g. "job_store.max_attempts = 0: must be at least 1".
  [[nodiscard]] std::optional<std::string> validate() const;
};

enum class CancelOutcome {
  Cancelled,        ///< it was queued and is now cancelled
  StopRequested,    ///< it is running; its worker stops after the current batch
  AlreadyFinished,  ///< done, failed or cancelled already; nothing changed
  NoSuchJob,
};

struct CancelResult {
  CancelOutcome outcome = CancelOutcome::NoSuchJob;
  std::optional<JobStatus> status;  ///< after the call; nullopt for NoSuchJob
  std::string message;              ///< e.g. "job 3 cancelled (it was queued)"
};

class JobStore {
 public:
  /// The schema this build writes (PRAGMA user_version). A newer file is refused.
  /// Columns added since (job_file, base_dir, planned_evaluations, eta_s) have defaults and
  /// are added by open() when missing, so such an addition needs no new version: older
  /// builds name their columns and ignore the new ones.
  static constexpr int kSchemaVersion = 1;
  /// PRAGMA application_id of a job store: "QTJS".
  static constexpr int kApplicationId = 0x51544A53;

  /// Opens (and with create = true creates, with its directory) the store at `file`.
  /// Throws JobStoreError with a sentence: "<path>: not a quadtune job store (file is not a
  /// database)", "<path>: no job store here (nothing has been submitted yet)", a newer
  /// schema, permissions; JobStoreLocked if another process holds the lock too long;
  /// std::invalid_argument if options are invalid.
  static JobStore open(const std::filesystem::path& file, bool create = true,
                       JobStoreOptions options = {});

  /// Opens an existing store for reading only (SQLITE_OPEN_READONLY, query_only): what the
  /// dashboard reads with, so that it can never write to a store workers use. In WAL mode a
  /// reader neither blocks nor is blocked by a writer. Every writing call on it throws
  /// JobStoreError. Throws as open() does; a store written by a build older than its
  /// columns says to open it once with `quadtune status`, which adds them.
  static JobStore open_read_only(const std::filesystem::path& file, JobStoreOptions options = {});

  /// Adds a queued job and returns its id (ids start at 1 and are never reused).
  std::int64_t submit(std::string_view name, std::string_view job_toml, int priority = 0);
  /// The same, remembering where the job file was (JobRecord::job_file, base_dir).
  std::int64_t submit(std::string_view name, std::string_view job_toml, int priority,
                      const JobSource& source);

  [[nodiscard]] std::optional<JobRecord> get(std::int64_t id);
  /// Every job, by id.
  [[nodiscard]] std::vector<JobRecord> list();
  /// One page of the queue, newest first, without the job texts (the dashboard's list).
  [[nodiscard]] JobPage list_page(const JobQuery& query);

  /// Registers a study report (the absolute path of its report.html); returns its id.
  std::int64_t register_report(std::string_view title, const std::filesystem::path& report_html);
  /// Every registered report, newest first.
  [[nodiscard]] std::vector<ReportRecord> list_reports();
  [[nodiscard]] std::optional<ReportRecord> get_report(std::int64_t id);

  /// In one transaction: takes back every expired lease (requeue_expired_leases), then gives
  /// the queued job with the highest priority, then the oldest created_at, then the lowest
  /// id, to `worker_id` until now + lease_seconds: status running, attempts + 1, progress
  /// cleared. nullopt when nothing is queued.
  [[nodiscard]] std::optional<JobRecord> claim_next(const std::string& worker_id,
                                                    double lease_seconds);

  /// Heartbeat: lease_expires_at = now + lease_seconds. false if the job is no longer this
  /// worker's. A lease that has run out but not yet been taken back is still the worker's.
  [[nodiscard]] bool renew_lease(std::int64_t id, const std::string& worker_id,
                                 double lease_seconds);

  /// false (and nothing written) if the job is no longer this worker's.
  [[nodiscard]] bool update_progress(std::int64_t id, const std::string& worker_id,
                                     long evaluations, std::optional<double> best_cost);
  /// The same with the run's plan and ETA (shown by `quadtune status`).
  [[nodiscard]] bool update_progress(std::int64_t id, const std::string& worker_id,
                                     const JobProgressReport& report);

  /// Ends the worker's run: status (Done, Failed or Cancelled; anything else throws
  /// std::invalid_argument), finished_at = now, error, and result_dir unless it is empty
  /// (then the one from set_result_dir stays). false if the job is no longer this worker's,
  /// in which case the new owner's state is untouched.
  [[nodiscard]] bool finish(std::int64_t id, const std::string& worker_id, JobStatus status,
                            const std::string& result_dir, const std::string& error);

  /// Queued -> cancelled at once; running -> cancel_requested (the worker polls
  /// is_cancel_requested and stops after its batch); finished -> says so.
  CancelResult request_cancel(std::int64_t id);

  /// True when a cancel was requested or the job is already cancelled. Throws for an unknown id.
  [[nodiscard]] bool is_cancel_requested(std::int64_t id);

  /// A worker stopping cleanly (SIGINT) gives its job back: queued, worker and lease cleared,
  /// progress cleared, and the attempt it used is returned (attempts - 1), because an
  /// interruption says nothing about the job. If a cancel was requested meanwhile the job
  /// becomes cancelled instead. false if the job is no longer this worker's.
  [[nodiscard]] bool requeue(std::int64_t id, const std::string& worker_id);

  /// Records where a job's results go (a worker sets it when it starts). Throws for an
  /// unknown id.
  void set_result_dir(std::int64_t id, const std::string& dir);

  /// Takes back every running job whose lease_expires_at < now: to cancelled if a cancel was
  /// requested, to failed ("lease expired 3 times (worker died?); last worker: w") once
  /// attempts >= max_attempts, otherwise to queued. Returns how many. claim_next calls it.
  int requeue_expired_leases();

  int max_attempts() const { return options_.max_attempts; }
  const std::filesystem::path& path() const { return file_; }

 private:
  JobStore(std::filesystem::path file, sqlite::Db db, JobStoreOptions options);

  double now() const;
  void initialize_schema();
  void add_missing_columns();
  void add_missing_tables();
  void check_columns_present();
  int requeue_expired_locked(double now);
  std::optional<JobRecord> get_locked(std::int64_t id);
  // Runs f inside BEGIN IMMEDIATE ... COMMIT, turning sqlite errors into JobStoreError.
  template <class F>
  auto write(F&& f) -> decltype(f());
  template <class F>
  auto guarded(F&& f) const -> decltype(f());

  std::filesystem::path file_;
  sqlite::Db db_;
  JobStoreOptions options_;
};

}  // namespace quadtune
