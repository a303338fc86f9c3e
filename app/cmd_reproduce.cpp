// quadtune reproduce: the paper's study (four controllers, two tasks, four cases) with a report.
#include <iostream>

#include "app/command_registry.hpp"
#include "app/progress.hpp"
#include "app/stop_signal.hpp"
#include "study/study.hpp"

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
};

int run_reproduce(const ReproduceFlags& f) {
  StudyOptions o;
  o.quick = f.quick;
  o.out = f.out;
  o.threads = f.threads;
  o.seed = f.seed;
  o.resume = f.resume;
  o.generations = f.generations;
  o.data_dir = f.data;
  if (auto e = o.validate()) throw UsageError(e->substr(e->find('.') + 1).insert(0, "--"));
  install_stop_handlers();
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
              << (f.quick ? " --quick" : "") << "\n";
    return 128 + stop_signal();
  }
  write_study_outputs(r);
  std::cout << "quadtune reproduce: done in " << format_duration(r.wall_s) << (f.quick ? " (quick run)" : "")
            << "\n  report   " << (f.out + "/report.html") << "\n  tables   " << f.out
            << "/tables/\n  findings " << f.out << "/findings.md\n  gains    " << f.out << "/gains/\n";
  return 0;
}

CommandRegistrar reg(50, [](CLI::App& root, int& exit_code) {
  auto f = std::make_shared<ReproduceFlags>();
  CLI::App* cmd = root.add_subcommand(
      "reproduce",
      "Reproduce the paper's study: tune PC, WC, MC, SC on p2p and helix, evaluate NTNG, TG, "
      "NTNG-P, TG-P (and the paper's gains), under the paper and default profiles; write tables, "
      "findings and report.html");
  cmd->add_flag("--quick", f->quick, "small budgets (6 generations, 195 evaluations per tuning): minutes, not a night");
  cmd->add_option("--out", f->out, "output directory")->capture_default_str();
  cmd->add_option("--threads", f->threads, "worker threads (default: all cores)");
  cmd->add_option("--seed", f->seed, "seed of the optimizers and of the perturbed cases' noise")->capture_default_str();
  cmd->add_flag("--resume", f->resume, "continue an interrupted study from its checkpoints");
  cmd->add_option("--generations", f->generations, "cuckoo-search generations per tuning (full study)")
      ->capture_default_str();
  cmd->add_option("--data", f->data, "folder with gains/untuned/*.json")->capture_default_str();
  cmd->add_flag("--quiet", f->quiet, "no progress on stderr");
  cmd->callback([f, &exit_code] { exit_code = run_reproduce(*f); });
});

}  // namespace
}  // namespace quadtune::app
