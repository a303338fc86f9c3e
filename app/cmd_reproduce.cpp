// quadtune reproduce: the paper's study (four controllers, two tasks, four cases) with a report.
#include <iostream>

#include "app/command_registry.hpp"
#include "app/mpi_flags.hpp"
#if QUADTUNE_MPI
#include "app/mpi_session.hpp"
#endif
#include "app/progress.hpp"
#include "app/stop_signal.hpp"
#include "app/simd_flag.hpp"
#include "service/job_store.hpp"
#include "service/state_dir.hpp"
#include "study/study.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune::app {
namespace {

struct ReproduceFlags {
  bool quick = false;
  std::string out = "reproduce";
  int threads = 0;
  std::uint64_t seed = 1;
  bool resume = false;
  long generations = 200;
  std::string data = QUADTUNE_DATA_DIR;
  bool quiet = false;
  bool no_robust = false;
  bool no_auto = false;
  int seeds = 1;
  long validation_runs = 1000;
  long robust_evaluations = 3015;
  std::size_t robust_draws = 8;
  std::vector<std::string> robust_profiles = {"paper"};
  bool pareto = false;
  long pareto_evaluations = StudyOptions{}.pareto_evaluations;
  std::string simd;
  std::string state;  ///< a job store's state directory to register the report in ("" = none)
  MpiFlags mpi;
};


// The flags a --resume must repeat (the study refuses job files that differ).
std::string budget_flags(const ReproduceFlags& f) {
  std::string s = f.quick ? " --quick" : "";
  if (f.generations != 200) s += " --generations " + std::to_string(f.generations);
  if (f.seed != 1) s += " --seed " + std::to_string(f.seed);
  if (f.seeds != 1) s += " --seeds " + std::to_string(f.seeds);
  if (f.no_auto) s += " --no-auto";
  if (f.pareto) s += " --pareto";
  if (f.pareto_evaluations != StudyOptions{}.pareto_evaluations)
    s += " --pareto-evaluations " + std::to_string(f.pareto_evaluations);
  if (f.no_robust) return s + " --no-robust";
  if (f.validation_runs != 1000) s += " --validation-runs " + std::to_string(f.validation_runs);
  if (f.robust_evaluations != 3015) s += " --robust-evaluations " + std::to_string(f.robust_evaluations);
  if (f.robust_draws != 8) s += " --robust-draws " + std::to_string(f.robust_draws);
  if (f.robust_profiles != std::vector<std::string>{"paper"}) {
    s += " --robust-profiles ";
    for (std::size_t i = 0; i < f.robust_profiles.size(); ++i) s += (i ? "," : "") + f.robust_profiles[i];
  }
  return s;
}

int reproduce_on(const ReproduceFlags& f, SimulationBackend* backend, ValidationExecutor* validation) {
  StudyOptions o;
  o.backend = backend;
  o.validation_executor = validation;
  o.quick = f.quick;
  o.out = f.out;
  o.threads = f.threads;
  o.seed = f.seed;
  o.resume = f.resume;
  o.generations = f.generations;
  o.data_dir = f.data;
  o.robust = !f.no_robust;
  o.compare_auto = !f.no_auto;
  o.seeds = f.seeds;
  o.validation_runs = f.validation_runs;
  o.robust_evaluations = f.robust_evaluations;
  o.robust_draws = f.robust_draws;
  o.robust_profiles = f.robust_profiles;
  o.pareto = f.pareto;
  o.pareto_evaluations = f.pareto_evaluations;
  if (auto e = o.validate()) throw UsageError(e->substr(e->find('.') + 1).insert(0, "--"));
  o.should_stop = [] { return stop_requested(); };
  ProgressPrinter progress("  ");
  o.on_status = [&](const std::string& s) {
    progress.finish();
    if (!f.quiet) std::cerr << "quadtune reproduce: " << s << "\n";
  };
  if (!f.quiet) o.on_progress = [&](const TuneProgress& p) { progress(p); };
  if (f.quick)
    std::cerr << "quadtune reproduce: QUICK run: " << o.effective_generations()
              << " generations per tuning instead of " << f.generations
              << (o.robust ? ", " + std::to_string(o.effective_robust_evaluations()) +
                                 " evaluations per robust tuning and " +
                                 std::to_string(o.effective_validation_runs()) + " held-out runs"
                           : std::string())
              << (o.pareto ? ", two NSGA-II populations per Pareto job" : "")
              << "; the figures show the method, not the study's results\n";
  StudyResult r;
  try {
    r = run_study(o);
  } catch (...) {
    progress.finish();
    throw;  // main maps it to its exit code (app/exit_codes.hpp): an I/O failure is 1
  }
  progress.finish();
  if (r.interrupted) {
    std::cerr << "quadtune reproduce: interrupted; checkpoints are in " << f.out
              << "\n  continue with: quadtune reproduce --resume --out " << f.out
              << budget_flags(f) << "\n";
    return 128 + stop_signal();
  }
  write_study_outputs(r);
  std::cout << "quadtune reproduce: done in " << format_duration(r.wall_s) << (f.quick ? " (quick run)" : "")
            << (r.sessions > 1 ? "; " + format_duration(r.total_wall_s) + " over its " + std::to_string(r.sessions) +
                                     " sessions"
                               : std::string())
            << "\n  report   " << (f.out + "/report.html") << "\n  tables   " << f.out
            << "/tables/\n  findings " << f.out << "/findings.md\n  gains    " << f.out << "/gains/\n";
  if (!r.validations.empty())
    std::cout << "  held-out " << f.out << "/validation/ (" << r.validations.size()
              << " validations, tables/fragility.md)\n";
  if (!r.pareto.empty())
    std::cout << "  fronts   " << f.out << "/pareto/ (" << r.pareto.size()
              << " Pareto runs, front-<task>-<plant>.svg, fronts.md)\n";
  if (!f.state.empty()) {
    // The dashboard serves a report by this id only, so its URL never names a file.
    const std::filesystem::path report = std::filesystem::absolute(f.out) / "report.html";
    auto store = JobStore::open(job_store_path(std::filesystem::absolute(f.state)));
    const auto id = store.register_report("study in " + f.out + budget_flags(f), report);
    std::cout << "  dashboard report " << id << " in " << store.path().string()
              << " (quadtune serve: /reports/" << id << ")\n";
  }
  return 0;
}

int run_reproduce(const ReproduceFlags& f) {
  apply_simd_flag(f.simd);
  if (f.mpi.on) check_mpi_usable("reproduce", f.mpi);
  // On every rank: under mpirun a SIGINT reaches them all, and the other ranks wait for rank 0
  // to finish its batch and checkpoint instead of dying under it.
  install_stop_handlers();
#if QUADTUNE_MPI
  if (f.mpi.on) return run_mpi_ranks(f.mpi, f.threads, [&](MpiBackend& b) { return reproduce_on(f, &b, &b); });
#endif
  return reproduce_on(f, nullptr, nullptr);
}

CommandRegistrar register_reproduce(50, [](Command& root, int& exit_code) {
  auto f = std::make_shared<ReproduceFlags>();
  Command* cmd = root.add_subcommand(
      "reproduce",
      "Reproduce the paper's study: tune PC, WC, MC, SC on p2p and helix, evaluate NTNG, TG, "
      "NTNG-P, TG-P (and the paper's gains), under the paper and default profiles; add robust "
      "tunings (TG-R), a held-out validation of every gain set and the same tunings by auto "
      "(TG-A, against the paper's cuckoo search); write tables, findings and report.html");
  cmd->footer(
      "TG-R is tuned on the paper's perturbed plant crossed with an uncertainty set of 8 draws "
      "(true mass and inertias +-25 %, which contains the paper's x1.2, thrust and drag "
      "coefficients, a wind of up to 1.5 m/s; CVaR of the worst quarter; Theorem 1 for PC). "
      "The untuned, TG, TG-R and the paper's gains of each controller and task are validated on "
      "the same held-out runs, drawn from that set with a seed no tuning saw; tables/fragility.md "
      "lists failures, the 95 % Clopper-Pearson bound, median and worst L and the infeasible "
      "fraction side by side. --seeds K repeats TG and TG-R with K optimizer seeds; each verdict "
      "then reads \"holds in k of K\". An interrupted study continues with --resume and the same "
      "flags; finished tunings and validations are read back, so the outputs equal an "
      "uninterrupted run's. --pareto adds, per controller and task of the paper profile, the front "
      "of tracking against above-hover electrical power (NSGA-II) on the nominal plant and on "
      "TG-R's robust set, in OUT/pareto/, and says in findings.md which controller dominates where. "
      "See docs/reproduce.md.");
  cmd->add_flag("--quick", f->quick, "small budgets (6 generations, 195 evaluations per tuning; TG-R 15 evaluations, 30 held-out runs): minutes, not a night");
  cmd->add_option("--out", f->out, "output directory")->capture_default_str();
  cmd->add_option("--threads", f->threads, "worker threads (default: all cores)");
  add_simd_flag(cmd, &f->simd);
  cmd->add_option("--seed", f->seed, "seed of the optimizers and of the perturbed cases' noise")->capture_default_str();
  cmd->add_flag("--resume", f->resume, "continue an interrupted study from its checkpoints");
  cmd->add_option("--generations", f->generations, "cuckoo-search generations per tuning (full study)")
      ->capture_default_str();
  cmd->add_option("--data", f->data, "folder with gains/untuned/*.json")->capture_default_str();
  cmd->add_flag("--quiet", f->quiet, "no progress on stderr");
  cmd->add_option("--state", f->state,
                  "register report.html in the job store of this state directory, so that "
                  "quadtune serve shows it at /reports/N");
  cmd->add_flag("--no-robust", f->no_robust,
                "skip the robust part (TG-R tunings and held-out validations): the study as before");
  cmd->add_flag("--no-auto", f->no_auto,
                "skip TG-A, the comparison tunings by auto (quadtune's default optimizer) of every TG job");
  cmd->add_option("--seeds", f->seeds,
                  "optimizer seeds per tuning (TG and TG-R); verdicts read \"holds in k of K\"")
      ->capture_default_str();
  cmd->add_option("--validation-runs", f->validation_runs,
                  "held-out runs per gain set (full study; --quick uses at most 30)")
      ->capture_default_str();
  cmd->add_option("--robust-evaluations", f->robust_evaluations,
                  "evaluations per TG-R tuning (full study; --quick uses at most 15)")
      ->capture_default_str();
  cmd->add_option("--robust-draws", f->robust_draws, "draws of the TG-R uncertainty set")
      ->capture_default_str();
  cmd->add_option("--robust-profiles", f->robust_profiles,
                  "profiles with a robust part, comma-separated (paper, default)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_flag("--pareto", f->pareto,
                "add the power-tracking fronts: a Pareto job (tracking vs above-hover electrical power, "
                "NSGA-II) per controller and task, nominal and on TG-R's robust set, in OUT/pareto/");
  cmd->add_option("--pareto-evaluations", f->pareto_evaluations,
                  "evaluations per Pareto job (full study; --quick uses two NSGA-II populations)")
      ->capture_default_str();
  add_mpi_flags(cmd, &f->mpi);
  cmd->callback([f, &exit_code] { exit_code = run_reproduce(*f); });
});

}  // namespace
}  // namespace quadtune::app
