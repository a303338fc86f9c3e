#pragma once
// The MPI back-end of the evaluation seam (docs/distributed.md). Rank 0 runs the optimizer and
// owns an MpiBackend; every other rank runs serve_mpi_worker() until rank 0 says stop. A batch
// is cut into chunks of consecutive (candidate, case) pairs k = c * S + s; rank 0 keeps two
// chunks in flight per worker (so a worker never waits for the next while rank 0 is busy),
// evaluates chunks itself between polls, and writes each outcome by its index k. A closing
// validation goes the same way, its chunks made of ValidationPlan batches. Neither the number
// of ranks nor the chunking can change a bit of the output: every pair is the same
// computation on every rank (the same job text, the same gain vectors, the same binary), and
// the aggregation runs on rank 0 in index order.
//
// Compiled only when the build has MPI (QUADTUNE_MPI); the non-MPI build has no MPI symbol.
#include "tuner/evaluation/mpi_c.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <filesystem>
#include <string>
#include <vector>

#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/evaluation/thread_backend.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune {

struct JobSpec;

struct MpiBackendOptions {
  /// [s] the longest rank 0 waits for one chunk from the moment the worker could start it;
  /// past it the run stops (a hung rank). 0: wait for ever.
  double chunk_timeout_s = 600.0;
  /// Pairs per chunk of a tuning batch; 0: 8 (one SIMD lane group) x the rank's threads.
  long chunk_pairs = 0;
  /// Validation batches (up to 8 runs each) per chunk; 0: the rank's threads.
  long chunk_batches = 0;
};

/// Work whose unit is larger than a simulation (a whole optimizer run of bench-optimizers):
/// task `i` of a `setup` (text the command defines) computed into text. Called on any thread;
/// must give the same text for the same (setup, i) on every rank.
using MpiTaskHandler = std::function<std::string(const std::string& setup, std::size_t i)>;

/// What the messages cost: the figures of bench/bench_mpi_batch.cpp.
struct MpiBatchStats {
  long batches = 0;
  long chunks = 0;               ///< chunks handed out (workers and rank 0)
  long remote_chunks = 0;        ///< of them, to other ranks
  double wall_s = 0.0;           ///< inside run(), summed over batches
  double local_sim_s = 0.0;      ///< rank 0 simulating its own chunks
  double remote_sim_s = 0.0;     ///< the other ranks simulating (as they report it)
  double rank0_mpi_s = 0.0;      ///< rank 0 inside MPI calls (send, probe, receive, test), wall time
  double rank0_mpi_cpu_s = 0.0;  ///< the same in rank 0's CPU time (not inflated by a busy machine)
  double rank0_wait_s = 0.0;     ///< rank 0 with nothing to do, waiting for results
  double chunk_latency_s = 0.0;  ///< summed over remote chunks: round trip minus the worker's compute
};

/// Where a rank runs: for messages that name it.
struct MpiRankInfo {
  int threads = 1;
  std::string host;
};

/// Rank 0's side. Construct on rank 0 only, with every rank's thread count and host (index =
/// rank); finish() (or the destructor) tells every worker to stop.
class MpiBackend final : public SimulationBackend, public ValidationExecutor {
 public:
  MpiBackend(MPI_Comm comm, std::vector<MpiRankInfo> ranks, int threads, MpiBackendOptions options);
  ~MpiBackend() override;
  MpiBackend(const MpiBackend&) = delete;
  MpiBackend& operator=(const MpiBackend&) = delete;

  void run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
           std::span<RunOutcome> out) override;
  void run(const ValidationPlan& plan, std::span<ValidationRunRecord> records,
           const std::function<void(std::size_t batch)>& on_batch) override;
  /// Sends the job to every worker rank (its text, and the base gains it refers to) unless it
  /// is the job they have: a worker rank evaluates only the job it was last sent.
  void begin_job(const JobSpec& job, const std::string& job_text) override;
  [[nodiscard]] int threads() const override { return local_.threads(); }
  [[nodiscard]] const char* name() const override { return "mpi"; }

  /// Tasks [0, n) of `setup`, spread over the ranks one task per thread at a time (rank 0's
  /// own with `compute`, the others' with the handler they serve with); take(i, result) is
  /// called on this thread for every task, in no particular order.
  void run_tasks(const std::string& setup, std::size_t n, const MpiTaskHandler& compute,
                 const std::function<void(std::size_t, std::string)>& take);

  /// Sends every worker the stop message with the exit code it should end with (once).
  void finish(int exit_code);
  [[nodiscard]] int ranks() const { return static_cast<int>(ranks_.size()); }
  [[nodiscard]] const MpiBatchStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

 private:
  struct Chunk;
  template <class Dispatch>
  void drive(std::size_t units, const std::vector<long>& chunk_of_rank, Dispatch& d);

  MPI_Comm comm_;
  std::vector<MpiRankInfo> ranks_;
  ThreadBackend local_;
  MpiBackendOptions options_;
  std::uint64_t task_ = 0;  // numbers every batch and validation, so a stale message is caught
  bool finished_ = false;
  bool job_sent_ = false;
  std::string job_text_;
  std::filesystem::path job_file_;
  MpiBatchStats stats_;
};

/// A worker rank's loop: receives jobs, batches and chunks from rank 0, evaluates them on
/// `threads` threads, sends the outcomes back, until rank 0 says stop. Returns the exit code
/// rank 0 sent. A batch is of the job rank 0 sent last (MpiBackend::begin_job), so one MPI job
/// can run many quadtune jobs (worker --mpi, reproduce --mpi).
/// `tasks` computes what run_tasks hands out (empty: the command has none).
int serve_mpi_worker(MPI_Comm comm, int threads, const MpiTaskHandler& tasks = {});

/// The tags of the protocol (docs/distributed.md#protocol).
enum MpiTag : int {
  kMpiTagBatch = 11,       ///< rank 0 -> worker: a tuning batch's candidates
  kMpiTagChunk = 12,       ///< rank 0 -> worker: pairs [begin, end) of the current batch
  kMpiTagResult = 13,      ///< worker -> rank 0: their outcomes
  kMpiTagValidation = 14,  ///< rank 0 -> worker: a validation plan's gains and options
  kMpiTagJob = 15,         ///< rank 0 -> worker: the job the next batches are of
  kMpiTagTasks = 16,       ///< rank 0 -> worker: the setup of run_tasks' tasks
  kMpiTagStop = 19,        ///< rank 0 -> worker: leave the loop with this exit code
};

}  // namespace quadtune
