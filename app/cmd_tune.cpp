// quadtune tune: run one tuning job in the foreground.
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/command_registry.hpp"
#include "app/job_loading.hpp"
#include "app/mpi_flags.hpp"
#if QUADTUNE_MPI
#include "app/mpi_session.hpp"
#endif
#include "app/progress.hpp"
#include "app/simd_flag.hpp"
#include "app/stop_signal.hpp"
#include "core/join.hpp"
#include "core/simd/lane_batch.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/lane_coverage.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/jobs/pareto_run.hpp"
#include "tuner/jobs/run_parts.hpp"
#include "tuner/jobs/tune_run.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/robust/validation_verdict.hpp"

namespace quadtune::app {
namespace {

struct TuneFlags {
  std::string job_file;
  int threads = 0;
  bool resume = false;
  std::string out;
  bool quiet = false;
  bool dry_run = false;
  std::string simd;
  MpiFlags mpi;
};

std::string duration_text(double s) {
  std::ostringstream os;
  os << std::setprecision(3);
  if (s < 120) os << s << " s";
  else if (s < 7200) os << s / 60 << " min";
  else os << s / 3600 << " h";
  return os.str();
}

/// `tune --dry-run`: what the run would do and roughly how long, from a few timed
/// simulations at the base gains; writes nothing.
int run_dry(const TuneFlags& f, const JobSpec& job) {
  TuningObjective objective(job, f.threads);
  const long cases = static_cast<long>(objective.case_set().size());
  const OptimizerOptions options = optimizer_options_for(job, objective.case_set().size());
  const long planned = planned_evaluations(job.algorithm, options, job.budget);
  // The phases of the run, each with the batch size that bounds its parallelism: one for every
  // algorithm but auto (docs/optimizers.md#auto), a local phase and a global one.
  const std::vector<OptimizerPhase> phases = planned_phases(job.algorithm, options, job.space.dim(), job.budget);
  // Points per batch of the first phase (auto: its local phase; its CMA-ES phase is in the plan).
  const long batch = phases.front().batch;
  // The base gains, in the order of the job's free gains.
  Eigen::VectorXd base(job.space.dim());
  for (int i = 0; i < job.space.dim(); ++i) {
    const auto& names = job.base_gains.names;
    const auto it = std::find(names.begin(), names.end(), job.space.names[static_cast<size_t>(i)]);
    base[i] = job.base_gains.values[static_cast<Eigen::Index>(it - names.begin())];
  }
  const Eigen::VectorXd unit = job.space.to_unit(base).cwiseMax(0.0).cwiseMin(1.0);
  const Eigen::VectorXd params = job.space.to_params(unit);
  // Seconds per call of `once`, called until `min_calls` calls and >= 0.2 s (or 20 calls).
  const auto seconds_per_call = [](long min_calls, const auto& once) {
    long calls = 0;
    double took = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (; calls < 20 && (calls < min_calls || took < 0.2); ++calls) {
      once();
      took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return took / static_cast<double>(calls);
  };
  const auto ceil_div = [](long a, long b) { return (a + b - 1) / b; };
  // Whole passes over the cases at the base gains, one simulation at a time (>= 3 in all).
  const double per_sim =
      seconds_per_call(ceil_div(3, cases), [&] { (void)objective.cost_of_params(params); }) /
      static_cast<double>(cases);
  // A batch of several points runs in SIMD lanes, kLaneWidth runs of a case for about the price
  // of two scalar ones (docs/model.md#simulations-in-lanes): time a full lane batch as well, so
  // that a population phase is not estimated at the scalar price. 0: lanes off.
  double lane_batch_s = 0.0;  // one batch of kLaneWidth runs of one case
  const bool population = std::any_of(phases.begin(), phases.end(), [](const OptimizerPhase& p) { return p.batch > 1; });
  // One point's cases go to the lanes too, grouped by scenario (its draws share a setup): a
  // scenario of n >= 2 cases is ceil(n / kLaneWidth) lane batches; one of a single case, or one
  // the lanes refuse, runs its cases one at a time.
  long point_lane_batches = 0, point_alone = 0;
  {
    const CaseSet& cs = objective.case_set();
    const std::vector<std::size_t> per_scenario = cs.cases_per_scenario();
    for (std::size_t sc = 0; sc < per_scenario.size(); ++sc) {
      const long n = static_cast<long>(per_scenario[sc]);
      if (n >= 2 && lanes_enabled() && !lanes_unsupported(cs.setup(sc)))
        point_lane_batches += ceil_div(n, kLaneWidth);
      else
        point_alone += n;
    }
  }
  if (lanes_enabled() && (population || point_lane_batches > 0)) {
    const std::vector<Eigen::VectorXd> points(kLaneWidth, unit);
    std::vector<double> costs(kLaneWidth);
    // A call is `cases` lane batches, spread over the objective's threads.
    lane_batch_s = seconds_per_call(2, [&] { objective.evaluate(points, costs); }) /
                   static_cast<double>(ceil_div(cases, objective.threads()));
  }
  const long parallel = std::max(1L, std::min<long>(objective.threads(), batch * cases));
  const std::filesystem::path out = f.out.empty() ? job.output : std::filesystem::path(f.out);
  std::cout << "quadtune tune --dry-run: " << job.name << " (nothing run, nothing written)\n"
            << "  algorithm    " << job.algorithm << ", seed " << job.seed << ", " << job.space.dim()
            << " free gains, batches of " << batch << "\n";
  if (phases.size() > 1) {
    std::vector<std::string> parts;
    for (const OptimizerPhase& p : phases)
      parts.push_back(p.algorithm + (p.evaluations > 0 ? " for " + std::to_string(p.evaluations) + " evaluations"
                                : planned > 0       ? " for what the phase before leaves if it ends early"
                                                    : " until it ends") +
                      " (batches of " + std::to_string(p.batch) + ")");
    std::cout << "  phases       " << join(parts, ", then ") << "\n";
  }
  std::cout << "  cases        " << cases << " per evaluation (" << job.scenarios.size() << (job.scenarios.size() == 1 ? " scenario" : " scenarios")
            << (job.uncertainty.empty() ? "" : " x " + std::to_string(job.uncertainty.samples) + " draws") << ")\n";
  const std::vector<std::string> outside = outside_lanes(objective.case_set(), job);
  if (outside.empty()) std::cout << "  lanes        every case can run in SIMD lanes (" << lane_target_in_use() << ")\n";
  for (const std::string& line : outside) std::cout << "  lanes        " << line << "\n";
  if (planned > 0) {
    double est = 0.0;
    for (const OptimizerPhase& p : phases) {
      if (p.batch > 1 && lane_batch_s > 0.0) {
        // Each generation: ceil(batch / kLaneWidth) lane batches per case, on the threads.
        const long rounds = ceil_div(ceil_div(p.batch, kLaneWidth) * cases, objective.threads());
        est += static_cast<double>(ceil_div(p.evaluations, p.batch) * rounds) * lane_batch_s;
        continue;
      }
      if (p.batch == 1 && lane_batch_s > 0.0 && point_lane_batches > 0) {
        // One point at a time: its lane batches on the threads, beside its cases run alone.
        const long threads = objective.threads();
        const double alone = point_alone == 0 ? 0.0
            : static_cast<double>(point_alone) * per_sim / static_cast<double>(std::min(threads, point_alone));
        est += static_cast<double>(p.evaluations) *
               std::max(static_cast<double>(ceil_div(point_lane_batches, threads)) * lane_batch_s, alone);
        continue;
      }
      const long par = std::max(1L, std::min<long>(objective.threads(), p.batch * cases));
      est += static_cast<double>(p.evaluations * cases) * per_sim / static_cast<double>(par);
    }
    std::cout << "  evaluations  " << planned << " planned (" << planned * cases << " simulations)\n"
              << "  estimate     " << duration_text(est) << " on " << objective.threads() << " threads ("
              << std::setprecision(3) << per_sim * 1e3 << " ms per simulation at the base gains, "
              << parallel << " at a time";
    if (lane_batch_s > 0.0)
      std::cout << "; " << lane_batch_s * 1e3 << " ms per batch of " << kLaneWidth << " in SIMD lanes";
    std::cout << "); the budget's other rules may end it sooner\n";
  } else {
    std::cout << "  evaluations  unknown: the budget is wall-clock only\n";
  }
  if (job.budget.wall_seconds > 0)
    std::cout << "  wall clock   at most " << duration_text(job.budget.wall_seconds) << "\n";
  std::cout << "  output       " << out.string() << (std::filesystem::exists(out) ? " (exists: tune refuses it unless --resume)" : "")
            << "\n";
  return 0;
}

/// What a Pareto run prints when it ends (docs/pareto.md#outputs).
int report_pareto(const TuneFlags& f, const JobSpec& job, const ParetoTuneResult& r) {
  const std::size_t points = r.optimizer.front.size();
  if (r.interrupted) {
    std::cerr << "quadtune tune: interrupted after " << r.optimizer.evaluations << " evaluations (front of "
              << points << " points); checkpoint written in " << r.out.string()
              << "\n  continue with: quadtune tune " << f.job_file << " --resume"
              << (f.out.empty() ? "" : " --out " + f.out) << "\n";
    return 128 + (stop_signal() ? stop_signal() : SIGINT);
  }
  std::cout << "quadtune tune: " << job.name << " finished: " << stop_reason_sentence(r.optimizer, job.budget) << "\n";
  if (r.validation) {
    std::cout << "  validation  of the knee point against the base gains:\n";
    for (const std::string& l : verdict_lines(r.validation->verdict, "              ", std::string(14, ' '), "  "))
      std::cout << l << "\n";
    std::cout << "              " << (r.out / "validation.html").string() << "\n";
  } else if (r.validation_error) {
    std::cout << "  validation  could not run: " << *r.validation_error << "\n";
  }
  std::vector<std::string> names;
  for (ObjectiveTerm t : r.objectives) names.push_back(objective_term_name(t));
  if (points == 0)
    std::cout << "  front       none: no point met the constraints; best.json holds the least infeasible one\n";
  else
    std::cout << "  front       " << points << " non-dominated gain sets over " << join(names) << ", hypervolume "
              << (r.optimizer.history.empty() ? 0.0 : r.optimizer.history.back().hypervolume) << "\n";
  if (r.knee) {
    const FrontEntry& k = r.front[*r.knee];
    std::cout << "  knee        point " << *r.knee << ":";
    for (std::size_t i = 0; i < names.size(); ++i) std::cout << " " << names[i] << " " << k.score.objectives[i];
    std::cout << "\n";
  }
  std::cout << "  base gains ";
  if (r.base_score.feasible())
    for (std::size_t i = 0; i < names.size(); ++i) std::cout << " " << names[i] << " " << r.base_score.objectives[i];
  else
    std::cout << " infeasible (violation " << r.base_score.violation << ")";
  std::cout << "\n  evaluations " << r.optimizer.evaluations << "\n"
            << "  results     " << (r.out / "front.csv").string() << ", " << (r.out / "front.svg").string()
            << "  (every point; quadtune export " << r.out.string() << " --point K|knee)\n"
            << "              " << (r.out / "best.json").string() << "  (the knee's gains; use with quadtune simulate --gains)\n"
            << "              " << (r.out / "history.csv").string() << " (hypervolume per generation), "
            << (r.out / "summary.json").string() << "\n";
  return 0;
}

/// The run on a loaded job; `backend` and `validation` null: this process's threads.
int tune_loaded(const TuneFlags& f, const JobFile& jf, SimulationBackend* backend,
                ValidationExecutor* validation) {
  const JobSpec& job = jf.spec;
  install_stop_handlers();
  TuneOptions o;
  o.backend = backend;
  o.validation_executor = validation;
  o.threads = f.threads;
  o.resume = f.resume;
  o.out = f.out;
  o.should_stop = [] { return stop_requested(); };
  ProgressPrinter progress("tune " + job.name + ":");
  RunsProgressPrinter validation_progress("tune " + job.name + ": validation");
  if (!f.quiet) {
    o.on_progress = [&progress](const TuneProgress& p) { progress(p); };
    // The tuning's bar line ends before the validation's starts.
    o.on_validation_progress = [&](std::size_t done, std::size_t total) {
      progress.finish();
      validation_progress(done, total);
    };
  }

  if (job.aggregate.mode == ObjectiveMode::Pareto) {
    ParetoTuneResult r;
    try {
      r = run_pareto_job(job, jf.text, o);
    } catch (...) {
      progress.finish();
      validation_progress.finish();
      throw;
    }
    progress.finish();
    validation_progress.finish();
    return report_pareto(f, job, r);
  }

  TuneResult r;
  try {
    r = run_tuning_job(job, jf.text, o);
  } catch (...) {
    progress.finish();
    validation_progress.finish();
    throw;  // main maps it to its exit code (app/exit_codes.hpp): a refusal 2, a failure 1
  }
  progress.finish();
  validation_progress.finish();
  if (r.interrupted) {
    std::cerr << "quadtune tune: interrupted after " << r.optimizer.evaluations
              << " evaluations (best " << r.optimizer.best_cost << "); checkpoint written in "
              << r.out.string() << "\n  continue with: quadtune tune " << f.job_file << " --resume"
              << (f.out.empty() ? "" : " --out " + f.out) << "\n";
    return 128 + (stop_signal() ? stop_signal() : SIGINT);
  }
  std::cout << "quadtune tune: " << job.name << " finished: "
            << stop_reason_sentence(r.optimizer, job.budget) << "\n";
  // The held-out comparison with the base gains comes first: it says whether to fly them.
  if (r.validation) {
    for (const std::string& l : verdict_lines(r.validation->verdict, "  validation  ", std::string(14, ' '), "  "))
      std::cout << l << "\n";
    std::cout << "              " << (r.out / "validation.html").string() << ", "
              << (r.out / "validation.json").string() << "\n";
  } else if (r.validation_error) {
    std::cout << "  validation  could not run: " << *r.validation_error << "\n";
  }
  std::cout << "  best cost   " << r.optimizer.best_cost << "  (base gains: " << r.base_cost << ", "
            << (r.base_cost > 0 ? 100.0 * (r.base_cost - r.optimizer.best_cost) / r.base_cost : 0.0)
            << " % lower, on the tuning's own cases)\n"
            << "  evaluations " << r.optimizer.evaluations << "\n"
            << "  results     " << (r.out / "best.json").string() << "  (tuned gains; use with "
            << "quadtune simulate --gains)\n"
            << "              " << (r.out / "history.csv").string() << ", "
            << (r.out / "summary.json").string() << ", " << (r.out / "tune.log").string() << "\n";
  for (const std::string& n : r.constraint_notes) std::cout << "  constraint  " << n << "\n";
  return 0;
}

int run_tune(const TuneFlags& f) {
  apply_simd_flag(f.simd);
  if (f.mpi.on) {
    check_mpi_usable("tune", f.mpi);
    if (f.dry_run) throw UsageError("tune --dry-run --mpi: a dry run runs nothing on other ranks; leave out --mpi");
#if QUADTUNE_MPI
    // On every rank: mpirun passes SIGINT/SIGTERM to all of them, and the other ranks must
    // finish the batch in flight with rank 0, which then checkpoints, rather than die under it.
    install_stop_handlers();
    return run_mpi_session(
        f.mpi, f.threads, [&] { return load_job_or_usage_error(f.job_file); },
        [&](const JobFile& jf, MpiBackend& b) { return tune_loaded(f, jf, &b, &b); });
#endif
  }
  const JobFile jf = load_job_or_usage_error(f.job_file);
  if (f.dry_run) return run_dry(f, jf.spec);
  return tune_loaded(f, jf, nullptr, nullptr);
}

CommandRegistrar register_tune(30, [](Command& root, int& exit_code) {
  auto f = std::make_shared<TuneFlags>();
  Command* cmd = root.add_subcommand(
      "tune", "Run a tuning job (TOML, see docs/jobs.md) in the foreground, with checkpoints");
  cmd->add_option("job", f->job_file, "job file, e.g. data/jobs/quick-pc-p2p.toml")->required();
  cmd->add_option("--threads", f->threads, "worker threads (default: all cores); results do not depend on it");
  cmd->add_flag("--resume", f->resume, "continue an interrupted run from its checkpoint");
  cmd->add_option("--out", f->out, "output directory (default: the job's `output`)");
  cmd->add_flag("--quiet", f->quiet, "no progress on stderr");
  cmd->add_flag("--dry-run", f->dry_run,
                "print the planned evaluations and an estimated time (a few timed simulations); write nothing");
  add_simd_flag(cmd, &f->simd);
  add_mpi_flags(cmd, &f->mpi);
  cmd->callback([f, &exit_code] { exit_code = run_tune(*f); });
});

}  // namespace
}  // namespace quadtune::app
