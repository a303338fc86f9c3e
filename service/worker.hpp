#pragma once
// The worker of the overnight service: claims queued jobs from the job store (priority, then
// age), runs each with run_tuning_job in its own output directory and records how it ended.
// A library function so that tests can run it in-process; `quadtune worker` wraps it.
//
// For one claimed job:
//   1. the output directory is <state>/runs/<id>-<name> (job_run_dir), recorded with
//      set_result_dir; an flock on <state>/locks/<id>.lock keeps two processes out of one directory even
//      when a slow worker has not yet noticed it lost its lease;
//   2. a heartbeat thread (its own store connection) renews the lease every lease/3; a refused
//      renewal means the job is no longer ours, and the run stops after its batch in flight;
//   3. the job is parsed from the stored text (origin = the submitted file, relative paths
//      against its folder) and run with resume = true when the directory holds a checkpoint
//      (a previous worker died), so a recovered job replays its logged batches instead of
//      starting again; a directory with best.json is a run that finished before its worker
//      could say so, and is marked done without running;
//   4. progress (evaluations, best L, plan, ETA) goes to the store at most every
//      progress_interval_s; cancel requests are polled at most every cancel_poll_interval_s;
//   5. the end: finished -> done; cancel requested -> cancelled (checkpoint kept); stopped by
//      the caller's should_stop (SIGINT/SIGTERM) -> requeue (the attempt is given back);
//      lease lost -> nothing is written (the new owner decides); anything thrown (JobError,
//      TuneError, any exception) -> failed with its text. A job never ends the worker.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace quadtune {

class SimulationBackend;
class ValidationExecutor;

enum class WorkerMode {
  Once,        ///< one job (or none), then return
  UntilEmpty,  ///< until no job is queued
  Watch,       ///< forever, polling an empty queue every poll_s (until should_stop)
};

struct WorkerOptions {
  std::filesystem::path state_dir;  ///< holds jobs.sqlite3 and runs/; empty = default_state_dir()
  int threads = 0;                  ///< evaluation threads per job; 0 = all cores
  WorkerMode mode = WorkerMode::UntilEmpty;
  double lease_s = 30.0;            ///< lease length [s]; renewed every lease_s / 3
  double poll_s = 5.0;              ///< Watch: wait between looks at an empty queue [s]
  double progress_interval_s = 1.0;     ///< at most one progress write per interval [s]
  double cancel_poll_interval_s = 1.0;  ///< at most one cancel check per interval [s]
  double progress_log_interval_s = 30.0;  ///< at most one progress line in the log [s]
  std::string worker_id;            ///< empty: "<host>:<pid>:<start time in ms>"
  int max_attempts = 3;             ///< expired leases before a job is failed (JobStoreOptions)
  int busy_timeout_ms = 5000;       ///< wait for another process's lock [ms]
  /// Unix time [s] of the store's leases and timestamps (JobStoreOptions::clock); empty = the
  /// system clock. Tests inject their own, so that a lease runs out without waiting for it.
  std::function<double()> clock;
  /// Polled between batches and between jobs: SIGINT/SIGTERM. Empty = never.
  std::function<bool()> should_stop;
  /// One line per event, without a newline (claimed, finished, re-queued, progress ...).
  std::function<void(const std::string&)> log;
  /// Where every job's simulations and closing validation run (not owned; null: this
  /// process's threads). `worker --mpi` sets both to its MpiBackend (TuneOptions::backend).
  SimulationBackend* backend = nullptr;
  ValidationExecutor* validation_executor = nullptr;

  /// Empty when valid; otherwise e.g. "worker.lease_s = 0: must be positive".
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct WorkerSummary {
  int done = 0;
  int failed = 0;
  int cancelled = 0;
  int requeued = 0;   ///< given back at a stop (should_stop) or because the directory was busy
  int lost = 0;       ///< leases lost while running (another worker took the job over)
  bool stopped = false;  ///< should_stop ended the loop
  [[nodiscard]] int jobs() const { return done + failed + cancelled + requeued + lost; }
};

/// <state_dir>/runs/<id>-<name>, the name reduced to [A-Za-z0-9._-] (others become '_').
[[nodiscard]] std::filesystem::path job_run_dir(const std::filesystem::path& state_dir,
                                                std::int64_t id, const std::string& name);

/// Runs jobs until the mode says to stop. Throws StateDirError (no state_dir and no default),
/// JobStoreError when the store cannot be
/// used at all (missing directory that cannot be made, not a job store, damaged);
/// std::invalid_argument for invalid options. A locked store only delays it (retries every
/// poll_s, at least 1 s).
WorkerSummary run_worker(const WorkerOptions& options);

}  // namespace quadtune
