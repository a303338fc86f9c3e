#pragma once
// The paper's study reproduced (Miranda-Colorado & Aguilar 2019, section 5): for every
// profile (paper, default), controller (PC, WC, MC, SC) and task (p2p, helix), tune with
// cuckoo search (15 nests, pa = 0.5) on the T references from the untuned gains, minimising L;
// then evaluate the cases NTNG, TG, NTNG-P, TG-P, and the paper's published gains in TG and
// TG-P (named PG and PG-P here).
//
// Each tuning is an ordinary tuning job (written to DIR/jobs/ so that it can be rerun alone)
// with its own checkpoint under DIR/tuning/, so the study resumes exactly like `tune`.
//
// The robust part (on unless StudyOptions::robust is false; docs/reproduce.md#robustness):
// per profile in robust_profiles, controller and task, a robust tuning TG-R on the paper's
// perturbed scenario crossed with an uncertainty set of robust_draws draws (Theorem 1 enforced
// for PC), and a held-out Monte-Carlo validation (tuner/robust/validation.hpp, validation_runs runs
// from one held-out seed per controller and task) of the untuned, TG, TG-R and the paper's
// gains, each written to DIR/validation/ and read back on resume. With seeds = K > 1 the TG
// and TG-R tunings are repeated with K optimizer seeds, and every verdict counts the seeds it
// holds in.
//
// The fronts (off unless StudyOptions::pareto; docs/reproduce.md#the-powertracking-fronts): per
// controller and task of the paper profile, a Pareto job of tracking against the above-hover
// electrical power (NSGA-II) on TG's problem and on TG-R's, its run folder DIR/pareto/<name>/.
#include <array>
#include <cstdint>
#include <filesystem>
#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "tuner/jobs/tune_run.hpp"

namespace quadtune {

struct StudyOptions {
  bool quick = false;                  ///< small budgets: minutes instead of a night
  long generations = 200;              ///< per tuning (full study); quick uses 6
  int nests = 15;                      ///< the paper's
  double pa = 0.5;                     ///< the paper's
  std::uint64_t seed = 1;              ///< optimizer seeds derive from it; also the noise seed
  int threads = 0;                     ///< 0 = all cores
  bool resume = false;
  std::filesystem::path out = "reproduce";
  std::filesystem::path data_dir;      ///< holds gains/untuned/*.json
  // The robust part and its repeats (docs/reproduce.md#robustness).
  bool robust = true;                  ///< TG-R tunings and held-out validations
  std::vector<std::string> robust_profiles = {"paper"};
  std::size_t robust_draws = 8;        ///< draws of the TG-R uncertainty set
  long robust_evaluations = 3015;      ///< per TG-R tuning (full study); quick uses 15
  long validation_runs = 1000;         ///< held-out runs per gain set (full study); quick uses 30
  int seeds = 1;                       ///< K: optimizer seeds per tuning (TG and TG-R)
  /// TG-A: every TG tuning again with algorithm = "auto" at cuckoo search's evaluation count,
  /// the same seeds K: the comparison of the paper's optimizer with quadtune's default
  /// (tables/auto_vs_csa; docs/reproduce.md#cuckoo-search-against-auto).
  bool compare_auto = true;
  /// The power-tracking fronts: a Pareto job per controller and task of the paper profile, on
  /// the nominal plant and on TG-R's robust set (docs/reproduce.md#the-powertracking-fronts).
  bool pareto = false;
  long pareto_evaluations = 2000;      ///< per Pareto job (full study); quick: 2 populations
  // Subsets, for tests and partial studies: empty = all. A selected tuning has the optimizer
  // seed it has in the whole study.
  std::vector<std::string> profiles;
  std::vector<ControllerKind> controllers;
  std::vector<TaskKind> tasks;
  std::function<bool()> should_stop;
  std::function<void(const std::string&)> on_status;  ///< one line per step, for people
  std::function<void(const TuneProgress&)> on_progress;  ///< inside each tuning run
  /// Where the tunings' simulations and the validations run (not owned; null: this process's
  /// threads): `reproduce --mpi` sets both to its MpiBackend. Results do not depend on it.
  SimulationBackend* backend = nullptr;
  ValidationExecutor* validation_executor = nullptr;

  [[nodiscard]] std::optional<std::string> validate() const;
  long effective_generations() const { return quick ? 6 : generations; }
  long effective_robust_evaluations() const { return quick ? std::min(15L, robust_evaluations) : robust_evaluations; }
  long effective_validation_runs() const { return quick ? std::min(30L, validation_runs) : validation_runs; }
  /// Evaluations of a Pareto job of controller `c`: pareto_evaluations, or with quick an initial
  /// population and one generation of NSGA-II's default population for c's gains.
  long effective_pareto_evaluations(ControllerKind c) const;
};

/// A time series thinned for plots (every `stride`-th grid sample).
struct ThinSeries {
  std::vector<double> t, L;
  std::vector<Vec3> e_pos, e_att;
  std::vector<Vec4> currents;
};

struct HistoryPoint {
  long evaluations = 0;
  double best = 0.0;
};

struct TuningRecord {
  std::string profile;               ///< "paper" | "default"
  std::string gain_set = "TG";       ///< "TG" (nominal plant), "TG-R" (robust), "TG-A" (TG's job by auto)
  int repeat = 1;                    ///< optimizer seed 1..K of the study
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  GainSet untuned, tuned;
  double base_cost = 0.0, best_cost = 0.0;
  long evaluations = 0;
  std::string stop_reason;
  std::vector<HistoryPoint> history;
  std::filesystem::path job_file, run_dir;
};

struct CaseRecord {
  std::string profile;
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  std::string case_name;             ///< NTNG, TG, NTNG-P, TG-P, PG, PG-P
  Scenario scenario;
  RunSummary summary;
  ThinSeries series;
  int repeat = 1;                    ///< which TG's seed (TG, TG-P); 1 for the others
};

/// The gain sets a held-out validation compares, in table order.
const std::vector<std::string>& study_validation_sets();  // untuned, TG, TG-R, PG

/// The summary of one held-out validation (tuner/robust/validation.hpp), as read back from its
/// validation.json, so that a resumed study reports exactly what a fresh one does.
struct ValidationRecord {
  std::string profile;
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  std::string gain_set;              ///< untuned, TG, TG-R, PG
  int repeat = 1;                    ///< optimizer seed of TG and TG-R; 1 for untuned and PG
  std::size_t runs = 0, failures = 0, completed = 0;
  double failure_upper_95 = 0.0;     ///< one-sided 95 % Clopper-Pearson upper bound
  std::optional<double> median_L, worst_L;  ///< over the completed runs
  double infeasible_fraction = 0.0;
  std::uint64_t seed = 0;            ///< the held-out draws' seed
  std::filesystem::path dir;         ///< holds validation.json and validation.html
};

/// One front of the --pareto part, as read back from its run's front.json: the points are
/// (tracking [m s], above-hover electrical power [W]), non-dominated, sorted by tracking.
struct ParetoFrontRecord {
  ControllerKind controller = ControllerKind::PC;
  TaskKind task = TaskKind::P2P;
  std::string plant;                              ///< "nominal" (TG's problem) | "robust" (TG-R's)
  std::vector<std::array<double, 2>> points;      ///< empty when no point was feasible
  std::optional<std::array<double, 2>> untuned;   ///< the untuned gains' objectives, when feasible
  std::optional<std::size_t> knee;                ///< the run's knee (docs/pareto.md#the-knee)
  long evaluations = 0;
  std::filesystem::path job_file, run_dir;
};

struct ReferenceCurve {
  TaskKind task = TaskKind::P2P;
  std::vector<double> t, x, y, z;
};

struct StudyResult {
  StudyOptions options;
  std::vector<TuningRecord> tunings;
  std::vector<CaseRecord> cases;
  std::vector<ReferenceCurve> references;   ///< T references of both tasks (Fig. 4)
  std::vector<TuningRecord> repeats;        ///< TG with optimizer seeds 2..K
  std::vector<CaseRecord> repeat_cases;     ///< TG and TG-P of those repeats
  std::vector<TuningRecord> robust;         ///< TG-R, seeds 1..K
  std::vector<TuningRecord> auto_tunings;   ///< TG-A, seeds 1..K (empty without compare_auto)
  std::vector<ValidationRecord> validations;
  std::vector<ParetoFrontRecord> pareto;    ///< with StudyOptions::pareto: controller, task, plant
  double pareto_wall_s = 0.0;               ///< this session's time in the Pareto part
  double wall_s = 0.0;        ///< this session's
  double total_wall_s = 0.0;  ///< every session's of this study (DIR/sessions.json)
  int sessions = 1;           ///< how many sessions ran it: the first and each --resume
  bool interrupted = false;
};

/// The case names in table order.
const std::vector<std::string>& study_case_names();

/// Runs (or resumes) the whole study. Throws TuneRefused for a study that cannot start (its
/// output directory holds another run or another study), GainSetError for unreadable shipped
/// gains, TuneError or std::runtime_error when a run or a write fails.
StudyResult run_study(const StudyOptions& o);

/// Writes tables (Markdown, CSV), gains, findings and report.html into o.out.
void write_study_outputs(const StudyResult& r);

}  // namespace quadtune
