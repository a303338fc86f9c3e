// quadtune tune: run one tuning job in the foreground.
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/command_registry.hpp"
#include "app/job_loading.hpp"
#include "app/progress.hpp"
#include "app/simd_flag.hpp"
#include "app/stop_signal.hpp"
#include "tuner/job.hpp"
#include "tuner/tune_run.hpp"

namespace quadtune::app {
namespace {

struct TuneFlags {
  std::string job_file;
  int threads = 0;
  bool resume = false;
  std::string out;
  bool quiet = false;
  std::string simd;
};

int run_tune(const TuneFlags& f) {
  apply_simd_flag(f.simd);
  const JobFile jf = load_job_or_usage_error(f.job_file);
  const JobSpec& job = jf.spec;

  install_stop_handlers();
  TuneOptions o;
  o.threads = f.threads;
  o.resume = f.resume;
  o.out = f.out;
  o.should_stop = [] { return stop_requested(); };
  ProgressPrinter progress("tune " + job.name + ":");
  if (!f.quiet) o.on_progress = [&progress](const TuneProgress& p) { progress(p); };

  TuneResult r;
  try {
    r = run_tuning_job(job, jf.text, o);
  } catch (...) {
    progress.finish();
    throw;  // main maps it to its exit code (app/exit_codes.hpp): a refusal 2, a failure 1
  }
  progress.finish();
  if (r.interrupted) {
    std::cerr << "quadtune tune: interrupted after " << r.optimizer.evaluations
              << " evaluations (best " << r.optimizer.best_cost << "); checkpoint written in "
              << r.out.string() << "\n  continue with: quadtune tune " << f.job_file << " --resume"
              << (f.out.empty() ? "" : " --out " + f.out) << "\n";
    return 128 + (stop_signal() ? stop_signal() : SIGINT);
  }
  std::cout << "quadtune tune: " << job.name << " finished: "
            << stop_reason_sentence(r.optimizer, job.budget) << "\n"
            << "  best cost   " << r.optimizer.best_cost << "  (base gains: " << r.base_cost << ", "
            << (r.base_cost > 0 ? 100.0 * (r.base_cost - r.optimizer.best_cost) / r.base_cost : 0.0)
            << " % lower)\n"
            << "  evaluations " << r.optimizer.evaluations << "\n"
            << "  results     " << (r.out / "best.json").string() << "  (tuned gains; use with "
            << "quadtune simulate --gains)\n"
            << "              " << (r.out / "history.csv").string() << ", "
            << (r.out / "summary.json").string() << ", " << (r.out / "tune.log").string() << "\n";
  for (const std::string& n : r.constraint_notes) std::cout << "  constraint  " << n << "\n";
  if (r.validation.contains("runs")) {
    const auto& v = r.validation;
    std::cout << "  validation  " << v["failures"].get<long>() << " of " << v["runs"].get<long>()
              << " held-out runs failed (failure probability <= "
              << std::setprecision(3) << 100.0 * v["failure_upper_95"].get<double>()
              << std::setprecision(6) << " % at 95 %), seed "
              << v["seed"].get<std::uint64_t>() << "\n"
              << "              " << (r.out / "validation.html").string() << ", "
              << (r.out / "validation.json").string() << "\n";
  } else if (r.validation.contains("error")) {
    std::cout << "  validation  could not run: " << r.validation["error"].get<std::string>() << "\n";
  }
  return 0;
}

CommandRegistrar reg(30, [](CLI::App& root, int& exit_code) {
  auto f = std::make_shared<TuneFlags>();
  CLI::App* cmd = root.add_subcommand(
      "tune", "Run a tuning job (TOML, see docs/jobs.md) in the foreground, with checkpoints");
  cmd->add_option("job", f->job_file, "job file, e.g. data/jobs/quick-pc-p2p.toml")->required();
  cmd->add_option("--threads", f->threads, "worker threads (default: all cores); results do not depend on it");
  cmd->add_flag("--resume", f->resume, "continue an interrupted run from its checkpoint");
  cmd->add_option("--out", f->out, "output directory (default: the job's `output`)");
  cmd->add_flag("--quiet", f->quiet, "no progress on stderr");
  add_simd_flag(cmd, &f->simd);
  cmd->callback([f, &exit_code] { exit_code = run_tune(*f); });
});

}  // namespace
}  // namespace quadtune::app
