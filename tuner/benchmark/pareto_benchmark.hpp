#pragma once
// The multi-objective benchmark (issue 28 item 4, `quadtune bench-pareto`,
// bench/results/pareto/pareto.md): quadtune's NSGA-II against pagmo's NSGA-II and Optuna's
// NSGA-II and TPE, by the hypervolume of each run's front at equal evaluation budgets.
//
// Problems: the test functions zdt1, zdt2, zdt3 (n = 30) and dtlz2 (m = 3, n = 12) of
// mo_test_functions.hpp, and two Pareto jobs of data/jobs/bench/ (pc-p2p: PC on p2p-T, nominal,
// tracking vs electrical above hover; sc-helix: SC on helix-T, nominal, tracking, mechanical,
// electrical), evaluated through the job's TuningObjective as a tuning run evaluates them.
//
// A run is (problem, method, budget, seed). Every method gets the same population N =
// nsga2_default_population(dim, budget) and the same count of evaluations, N floor(budget / N) (what
// NSGA-II spends: a generation that would exceed the budget is not started), no start point
// (the base gains are not given to anyone), and reports as its front the non-dominated
// feasible points of everything it evaluated (quadtune's NSGA-II keeps that archive itself;
// the references collect it from their evaluations), so the methods differ only in where they
// look.
//
// Files: DIR/runs/<problem>-b<budget>/<method>-seed<k>.json, one per run, schema
// "quadtune-pareto-run/1" (pareto_run_to_json), written to a temporary file and renamed, so a
// run cut short leaves no file that counts. A run whose file exists and matches its key
// (problem, method, budget, seed) is read back, not run again (delete the folder after
// changing a problem or the population rule). A
// reference that leaves a budget out writes <method>.skipped.json there instead (why, and the
// measured time per trial); the report lists it.
//
// Scoring (score_pareto_runs): every front file under DIR/runs, of every method. Per problem
// one reference point for all its runs, from the nadir z of all those fronts' points:
//   r_k = z_k + 0.1 |z_k|   (= 1.1 z_k for the positive objectives every problem here has),
// then each run's exact hypervolume (tuner/pareto/hypervolume.hpp) against it, and per
// (problem, budget, method) the median, min and max over the seeds. Scoring lives in C++ so
// that every number in the report comes from the one hypervolume the optimizer itself records
// (its 3-D sweep is O(n log n) where a Python one would be quadratic on DTLZ2's large fronts).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "tuner/pareto/pareto_optimizer.hpp"
#include "tuner/pareto/nsga2.hpp"

namespace quadtune {

/// One run's front as written and read back.
struct ParetoRunFile {
  std::string problem;   ///< "zdt1", "pc-p2p", ...
  std::string method;    ///< "nsga2-hv", "nsga2" (quadtune's two survivals), "pagmo-nsga2", "optuna-nsga2", "optuna-tpe"
  long budget = 0;       ///< the budget asked for
  std::uint64_t seed = 0;
  int population = 0;
  /// quadtune's NSGA-II: the swap_probability it ran with. A run file from before the option
  /// existed has none, and was made with SBX alone (0).
  std::optional<double> swap_probability;
  /// quadtune's NSGA-II: the children per generation (lambda) it ran with. A run file from before
  /// the option existed has none, and was made with lambda = population.
  std::optional<int> offspring;
  long evaluations = 0;  ///< spent
  std::vector<std::string> objectives;           ///< names, in the vectors' order
  std::vector<std::vector<double>> front;        ///< non-dominated feasible objective vectors
  double wall_s = 0.0;                           ///< [s] the one non-reproducible field
  bool from_cache = false;                       ///< not written: read back rather than run
};

/// A reference's note that it left a budget out ("<method>.skipped.json").
struct ParetoSkipNote {
  std::string problem, method;
  long budget = 0;
  std::string reason;
};

/// "quadtune-pareto-run/1": {schema, problem, method, budget, seed, population, evaluations,
/// objectives, front, wall_s}, and swap_probability and offspring when set.
[[nodiscard]] nlohmann::json pareto_run_to_json(const ParetoRunFile& run);
/// Its inverse; throws std::runtime_error naming the field when malformed.
[[nodiscard]] ParetoRunFile pareto_run_from_json(const nlohmann::json& j);
/// The file, or nullopt when it is missing, unreadable or not a whole run (a crash mid-write
/// cannot leave one: write_pareto_run_file renames).
[[nodiscard]] std::optional<ParetoRunFile> read_pareto_run_file(const std::filesystem::path& file);
/// Writes `file` atomically (a temporary file beside it, then a rename); creates its folder.
void write_pareto_run_file(const std::filesystem::path& file, const ParetoRunFile& run);
/// DIR/runs/<problem>-b<budget>/<method>-seed<k>.json
[[nodiscard]] std::filesystem::path pareto_run_path(const std::filesystem::path& dir, const std::string& problem,
                                                    long budget, const std::string& method, std::uint64_t seed);

/// A problem of the benchmark, ready to evaluate. For a job problem it owns the job and its
/// objective (evaluations on `threads` threads, lanes included).
struct ParetoBenchProblem {
  std::string name;
  std::string description;  ///< one line for the report
  int dim = 0;
  std::vector<std::string> objectives;
  ScoreObjective objective;
  std::shared_ptr<void> owner;  ///< keeps the job and its TuningObjective alive
  /// A job problem's start point (its base gains, unit cube); no benchmark front starts from
  /// it, only the single-objective optimum of its terms' sum (run_sum_optimum_once).
  std::optional<Eigen::VectorXd> start;
};

/// "zdt1", "zdt2", "zdt3", "dtlz2", "pc-p2p", "sc-helix".
[[nodiscard]] const std::vector<std::string>& pareto_benchmark_problem_names();
/// pc-p2p and sc-helix: the Pareto jobs data/jobs/bench/pareto-<name>.toml.
[[nodiscard]] bool is_pareto_job_problem(const std::string& name);
/// Throws std::invalid_argument for another name (listing the names), and what the job
/// reader throws for a job problem whose file is missing or bad.
[[nodiscard]] ParetoBenchProblem make_pareto_benchmark_problem(const std::string& name,
                                                               const std::filesystem::path& jobs_dir, int threads);

struct ParetoBenchmarkOptions {
  std::vector<std::string> problems = pareto_benchmark_problem_names();
  std::vector<long> budgets{1000, 5000, 20000};
  int seeds = 5;                 ///< seeds 1..K
  int threads = 0;               ///< evaluation threads of a job problem (0 = all cores); results do not depend on it
  std::filesystem::path out;     ///< DIR: runs/ below it
  std::filesystem::path jobs_dir;  ///< where pareto-pc-p2p.toml and pareto-sc-helix.toml are
  /// The single-objective optimum of a job problem's objectives' sum, its evaluations (0 = not
  /// run): the check that no front point dominates it and that the front comes within
  /// 1 % of its range of it (SumOptimumCheck).
  long sum_optimum_evaluations = 6000;
  /// quadtune's NSGA-II variants to run, by survival: hypervolume (method "nsga2-hv", the
  /// default survival) and crowding ("nsga2"). Each is its own method in DIR/runs and the report.
  std::vector<Nsga2Survival> survivals{Nsga2Options{}.survival};
  /// After each run (run now or read back), one call at a time: progress.
  std::function<void(const ParetoRunFile&)> on_run;

  /// e.g. "--budgets: 30 is below the population of 72 of zdt1" (checked per problem in run).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// Runs quadtune's NSGA-II for every (problem, budget, seed) whose file is missing, in that
/// order (problem-major), and returns every run's file, read back or new. Throws
/// std::invalid_argument for invalid options or a budget below a problem's population.
std::vector<ParetoRunFile> run_pareto_benchmark(const ParetoBenchmarkOptions& options);

/// One run of quadtune's NSGA-II on a problem: population N, N floor(budget / N) evaluations,
/// with the given survival (its method: pareto_nsga2_method).
[[nodiscard]] ParetoRunFile run_nsga2_once(const ParetoBenchProblem& problem, long budget, std::uint64_t seed,
                                           Nsga2Survival survival = Nsga2Options{}.survival);
/// "nsga2" (crowding survival) or "nsga2-hv" (hypervolume survival, the default).
[[nodiscard]] std::string pareto_nsga2_method(Nsga2Survival survival);
/// The method of NSGA-II's default survival ("nsga2-hv"): the targets' and the sum check's.
[[nodiscard]] std::string pareto_default_method();

/// The single-objective optimum of the sum of a job problem's objectives (unweighted: the same
/// terms as the front): `auto` with batch = 1 (Subplex from the base gains, then BIPOP-CMA-ES,
/// the best method per evaluation on these problems, bench/results/optimizers-suite) for
/// `evaluations`, seed 1; an infeasible point costs 1e6 plus its violation. Its file (method
/// "sum-optimum", the best feasible point's objectives as its one-point front) is
/// DIR/sum-optimum/<problem>.json, outside runs/: it is a check, not a front to score.
[[nodiscard]] ParetoRunFile run_sum_optimum_once(const ParetoBenchProblem& problem, long evaluations);
[[nodiscard]] std::filesystem::path sum_optimum_path(const std::filesystem::path& dir, const std::string& problem);

/// Where `point` lies against `front` (all objectives minimised): whether a front point
/// dominates it, and its distance to the front, min over the front's points p of
/// max_k |p_k - s_k| / range_k, range_k the front's extent in objective k (1 where that is 0).
struct FrontProximity {
  bool dominated = false;
  double distance = 0.0;
};
[[nodiscard]] FrontProximity front_proximity(const std::vector<std::vector<double>>& front,
                                             const std::vector<double>& point);

/// The check of the single-objective optimum against quadtune's NSGA-II fronts at the largest
/// budget run: met when no front point of any seed dominates it and the median distance over
/// the seeds is at most 1 %.
struct SumOptimumCheck {
  std::vector<double> point;  ///< the optimum's objectives
  long evaluations = 0;
  long budget = 0;            ///< the NSGA-II budget compared
  struct Seed {
    std::uint64_t seed = 0;
    FrontProximity proximity;
  };
  std::vector<Seed> seeds;
  double median_distance = 0.0;
  bool met = false;
};

struct ParetoCell {
  std::string method;
  std::vector<double> hypervolumes;  ///< by seed, in seed order
  std::vector<std::uint64_t> seeds;
  double median = 0.0, min = 0.0, max = 0.0;
  double wall_s_median = 0.0;
};

struct ParetoProblemScores {
  std::string problem;
  std::vector<std::string> objectives;
  std::vector<double> nadir;      ///< of all runs' fronts
  std::vector<double> reference;  ///< z + 0.1 |z|
  std::size_t runs = 0;
  /// budget -> cells by method (methods in the report's order)
  std::vector<std::pair<long, std::vector<ParetoCell>>> budgets;
  /// A job problem with a sum-optimum file and NSGA-II runs: the check.
  std::optional<SumOptimumCheck> sum_optimum;
};

struct ParetoScores {
  std::vector<ParetoProblemScores> problems;  ///< in pareto_benchmark_problem_names() order, then others by name
  std::vector<ParetoSkipNote> skipped;
};

/// Reads every run file and skip note under DIR/runs and scores them (above). Files that do
/// not parse are ignored (named in `ignored`, when given).
[[nodiscard]] ParetoScores score_pareto_runs(const std::filesystem::path& dir,
                                             std::vector<std::string>* ignored = nullptr);
/// The median of `v` (the mean of the middle two for an even count); throws for an empty one.
[[nodiscard]] double median_of(std::vector<double> v);

/// The report (pareto.md): per problem and budget the median [min .. max] hypervolume of each
/// method over its seeds, the reference points, the targets marked MET / NOT MET, the
/// skipped budgets, then `machine` and `commands` verbatim (Markdown).
[[nodiscard]] std::string pareto_report_markdown(const ParetoScores& scores, const std::string& machine,
                                                 const std::string& commands);
/// Every number of the report as JSON (pareto.json).
[[nodiscard]] nlohmann::json pareto_scores_to_json(const ParetoScores& scores);

}  // namespace quadtune
