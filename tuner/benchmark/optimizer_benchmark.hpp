#pragma once
// Optimizers compared at equal evaluation budget (issue 7, `quadtune bench-optimizers`): each
// algorithm runs K times (seeds 1..K) for at most `budget` evaluations on one problem, and
// every evaluation's cost is traced, so the number of evaluations a run needed to reach a
// target is exact (not rounded to a history record).
//
// Problems (tuning_problem_names()): "<controller>-<task>" for PC, WC, MC, SC on p2p-T and
// helix-T, nominal plant, under the paper profile of docs/model.md#3-scenarios (under the
// default profile L is nearly flat in the gains and every algorithm ties), the controller's
// gains in log bounds [g0 / 10, 10 g0] around a base set g0, every algorithm started from g0
// where it takes a start point; "robust-pc-p2p", the robust problem of
// data/jobs/robust-uncertain-pc-p2p.toml (8 drawn vehicles and winds, CVaR of the worst
// quarter, Theorem 1 enforced); or a test function of tuner/benchmark/test_functions.hpp in `dim`
// dimensions with its minimiser shifted off the centre.
//
// Targets: for pc-p2p, relative to f_best, the best value any run found:
//   target_j = f_best + tol_j |f_best|,   tol = 1e-1, 1e-2, 1e-3, 1e-4
// (L > 0 always); for a test function (minimum 0) absolute: target_j = 10^1 ... 10^-4.
// ECDF (Hansen et al., COCO): the fraction of (run, target) pairs of an algorithm reached
// within e evaluations, as a step function of e.
//
// Determinism: each run is a function of (problem, algorithm, seed, budget); runs are spread
// over `threads` workers, each run evaluating on one thread of its worker (population
// methods in SIMD lanes), and results are stored by run index, so the thread count changes
// only the wall times. A deterministic algorithm (deterministic_algorithms()) runs once, for
// seed 1, and that run stands for every seed.
//
// Resume: with a cache folder every finished run is written there (one JSON file, written
// whole or not at all) and a later benchmark with the same options reads it instead of
// running it again, so an interrupted benchmark loses at most the runs in flight.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace quadtune {

/// A tuning problem of the benchmark.
struct TuningProblem {
  std::string name;         ///< "pc-p2p", "robust-pc-p2p"
  std::string controller;   ///< "pc"
  std::string task;         ///< "p2p", "helix"
  bool robust = false;
  std::string description;  ///< one line for reports
};

/// pc-p2p, wc-p2p, mc-p2p, sc-p2p, pc-helix, wc-helix, mc-helix, sc-helix, robust-pc-p2p.
[[nodiscard]] const std::vector<std::string>& tuning_problem_names();
/// The problem named `name`; nullopt for a test function or an unknown name.
[[nodiscard]] std::optional<TuningProblem> tuning_problem(const std::string& name);

/// The algorithms whose runs do not depend on the seed (NLopt's DIRECT and DIRECT-L, MLSL on
/// its Sobol sequence, and its local methods but PRAXIS, which draws random numbers); the
/// benchmark runs them once.
[[nodiscard]] const std::vector<std::string>& deterministic_algorithms();

struct BenchmarkRun;

struct OptimizerBenchmarkOptions {
  std::string problem = "pc-p2p";   ///< a tuning_problem_names() or test_function_names() entry
  int dim = 10;                     ///< test functions only
  double shift = 0.3;               ///< test functions: minimiser moved by this fraction of the half-width
  std::string base_gains;           ///< tuning problems: "paper" or a gain-set file; empty: gains_dir
  std::string gains_dir;            ///< empty base_gains: <gains_dir>/<controller>.json if it exists, else "paper";
                                    ///< the description names it by the folder's last part ("untuned/pc.json")
  std::string cache_dir;            ///< finished runs are kept here and read back (resume); empty: none
  long budget = 500;                ///< evaluations per run (the same for every algorithm)
  int seeds = 5;                    ///< K runs per algorithm, seeds 1..K
  std::vector<std::string> algorithms;  ///< empty: default_benchmark_algorithms()
  int threads = 0;                  ///< workers running runs side by side; 0 = all cores
  /// Called after each run (run now or read from the cache), one call at a time: progress.
  std::function<void(const BenchmarkRun&)> on_run;
  /// Where the runs that are not read back run (bench-optimizers --mpi: MpiBackend::run_tasks
  /// over the ranks); empty: `threads` threads of this process. It must call done(i, text)
  /// once for every task i < n, on the calling thread, with run_benchmark_task(setup, i).
  std::function<void(const std::string& setup, std::size_t n,
                     const std::function<void(std::size_t i, const std::string& text)>& done)>
      spread;

  /// e.g. "budget = 10: cuckoo search needs at least one population (15 nests)".
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// csa, then every NLopt algorithm of nlopt_algorithm_names() but LN_NEWUOA_BOUND: its
/// bound-constrained subproblem (MMA) can loop without evaluating the objective, so no
/// evaluation budget ends it (NLopt issue #117; seen here on rastrigin in 5-D). It can still
/// be named in `algorithms`.
[[nodiscard]] std::vector<std::string> default_benchmark_algorithms();

/// One point of a best-so-far trace: after `evaluations` evaluations the best cost was `best`.
struct TracePoint {
  long evaluations = 0;
  double best = 0.0;
  double seconds = 0.0;  ///< wall time since the run started [s] (equal-time comparisons)
};

struct BenchmarkRun {
  std::string algorithm;
  std::uint64_t seed = 0;
  double best = 0.0;                ///< best cost found (+inf when nothing was evaluated)
  long evaluations = 0;
  std::string stop_reason;          ///< stop_reason_name()
  std::string message;              ///< the optimizer's message (the error when it failed)
  double wall_s = 0.0;              ///< [s], the one non-reproducible field
  std::vector<TracePoint> trace;    ///< one point per improvement, evaluations increasing
  bool from_cache = false;          ///< read back from the cache folder, not run now
};

/// The best cost a run had found after `seconds` of wall time (+inf before its first point).
[[nodiscard]] double best_at_time(const BenchmarkRun& run, double seconds);

/// Evaluations the run needed to reach `target` (best <= target), nullopt if it never did.
[[nodiscard]] std::optional<long> evaluations_to_reach(const BenchmarkRun& run, double target);

struct AlgorithmSummary {
  std::string algorithm;
  double median_best = 0.0;
  double q25_best = 0.0, q75_best = 0.0;  ///< quartiles of the best values (linear interpolation)
  std::vector<int> reached;               ///< per target: runs that reached it
  std::vector<std::optional<double>> median_evaluations;  ///< per target, over the runs that reached it
  double median_wall_s = 0.0;
  int failed = 0;                         ///< runs that ended with StopReason::Failed
};

struct EcdfPoint {
  long evaluations = 0;
  double fraction = 0.0;  ///< of (run, target) pairs reached within `evaluations`
};

/// The ECDF of `hits` (the evaluations at which each reached pair was reached) out of `pairs`
/// pairs: from (1, fraction at 1) to (budget, final fraction), one point per change.
[[nodiscard]] std::vector<EcdfPoint> ecdf_of(std::vector<long> hits, long pairs, long budget);

struct OptimizerBenchmarkResult {
  OptimizerBenchmarkOptions options;     ///< as run (algorithms filled in)
  std::string problem_description;       ///< one line for the report
  int dim = 0;
  bool relative_targets = true;          ///< pc-p2p: relative to f_best; test functions: absolute
  std::vector<double> tolerances;        ///< relative tolerances or the absolute targets
  double f_best = 0.0;                   ///< best value of any run
  std::vector<double> targets;           ///< the target values
  std::vector<BenchmarkRun> runs;        ///< algorithm-major, then seed
  std::vector<AlgorithmSummary> summaries;  ///< in the order of options.algorithms
  double wall_s = 0.0;                   ///< the whole benchmark [s]

  /// The ECDF of one algorithm over its runs and all targets, from (1, fraction at 1) to
  /// (budget, final fraction), one point per change.
  [[nodiscard]] std::vector<EcdfPoint> ecdf(const std::string& algorithm) const;
};

/// Runs the benchmark. Throws std::invalid_argument with the validate() text (or an unknown
/// algorithm's message), and whatever reading the base gains throws.
[[nodiscard]] OptimizerBenchmarkResult run_optimizer_benchmark(const OptimizerBenchmarkOptions& options);

/// The tasks of `spread`: the setup of the given runs (index = algorithm x seeds + seed - 1)
/// of a benchmark, self-contained (the base gains' text included: a process that runs a task
/// reads no file), and task i of it run into the run's JSON text. The same (setup, i) gives the
/// same run on any process of the same binary but for its wall times.
[[nodiscard]] std::string benchmark_task_setup(const OptimizerBenchmarkOptions& o, const std::vector<std::size_t>& runs);
[[nodiscard]] std::string run_benchmark_task(const std::string& setup, std::size_t i);

/// Quantile q in [0, 1] of the values by linear interpolation between order statistics
/// (type 7, the default of R and numpy); NaN for no values.
[[nodiscard]] double quantile(std::vector<double> values, double q);

}  // namespace quadtune
