// quadtune validate: Monte-Carlo validation of a gain set on a held-out draw of a job's
// uncertainty (docs/jobs.md#validation).
#include <filesystem>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/job_loading.hpp"
#include "app/mpi_flags.hpp"
#if QUADTUNE_MPI
#include "app/mpi_session.hpp"
#endif
#include "app/progress.hpp"
#include "app/simd_flag.hpp"
#include "core/gain_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune::app {
namespace {

namespace fs = std::filesystem;

struct ValidateFlags {
  std::string gains_file;
  std::string job_file;
  long runs = 0;             ///< given when count("--runs")
  std::uint64_t seed = 0;    ///< given when count("--seed")
  std::string out = ".";
  int threads = 0;
  bool quiet = false;
  bool json = false;
  bool runs_given = false, seed_given = false;
  std::string simd;
  MpiFlags mpi;
};

/// The validation of a loaded job; `executor` null: this process's threads.
int validate_loaded(const ValidateFlags& f, const JobFile& jf, ValidationExecutor* executor) {
  const JobSpec& job = jf.spec;
  GainSet gains;
  try {
    gains = read_gain_set(f.gains_file);
  } catch (const GainSetError& e) {
    throw UsageError(e.what());
  }
  if (gains.controller != job.controller)
    throw UsageError(f.gains_file + ": gains are for controller " +
                     std::string(controller_kind_name(gains.controller)) + ", but job " +
                     f.job_file + " tunes " + std::string(controller_kind_name(job.controller)));
  if (f.runs_given && f.runs < 1)
    throw UsageError("--runs = " + std::to_string(f.runs) + ": expected at least 1");
  if (!f.runs_given && job.validation.runs < 1)
    throw UsageError(f.job_file + ": validation.runs = " + std::to_string(job.validation.runs) +
                     " (validation off); give --runs N with N >= 1");
  if (f.threads < 0) throw UsageError("--threads = " + std::to_string(f.threads) + ": expected >= 0");
  if (fs::exists(f.out) && !fs::is_directory(f.out))
    throw UsageError("--out = " + f.out + ": exists and is not a directory");

  ValidationRunOptions o;
  if (f.runs_given) o.runs = static_cast<std::size_t>(f.runs);
  if (f.seed_given) o.seed = f.seed;
  o.threads = f.threads;
  o.gains_file = f.gains_file;
  o.executor = executor;
  RunsProgressPrinter progress("validate " + job.name + ":");
  if (!f.quiet)
    o.on_progress = [&progress](std::size_t done, std::size_t total) { progress(done, total); };

  // The job's base gains fly the same draws in the same pass: a set is judged against them.
  ValidationComparison c;
  try {
    c = validate_against_base(job, gains, o, "the gains");
  } catch (const std::invalid_argument& e) {
    progress.finish();
    throw UsageError(f.gains_file + ": " + e.what());
  }
  progress.finish();

  std::error_code ec;
  fs::create_directories(f.out, ec);
  if (ec) throw UsageError("--out = " + f.out + ": cannot create the directory: " + ec.message());
  write_validation(f.out, c);

  const ValidationSummary summary = validation_summary(c);
  const ValidationVerdict& verdict = summary.verdict;
  if (f.json) {
    nlohmann::json j = to_json(summary);
    j["validation_json"] = (fs::path(f.out) / "validation.json").string();
    j["validation_html"] = (fs::path(f.out) / "validation.html").string();
    std::cout << j.dump(2) << "\n";
  } else {
    // A px4 job's default base is recorded as "paper" too, but it is the x500's boot values.
    const std::string base = job.controller == ControllerKind::PX4 && job.base_gains_source == "paper"
                                 ? std::string("x500, PX4's boot values")
                                 : job.base_gains_source;
    std::cout << "quadtune validate: " << c.gains.controller << " gains " << f.gains_file << " on job "
              << job.name << " against its base gains (" << base << "): "
              << (verdict.refused() ? "do NOT fly them" : "no run failed") << "\n"
              << validation_text(c) << "  results       "
              << (fs::path(f.out) / "validation.json").string() << ", "
              << (fs::path(f.out) / "validation.html").string() << "\n";
  }
  return verdict.refused() ? 1 : 0;
}

int run_validate(const ValidateFlags& f) {
  apply_simd_flag(f.simd);
  if (f.mpi.on) {
    check_mpi_usable("validate", f.mpi);
#if QUADTUNE_MPI
    // Rank 0 reads the gain file too (validate_loaded): the plan carries the gains to the ranks.
    return run_mpi_session(
        f.mpi, f.threads, [&] { return load_job_or_usage_error(f.job_file); },
        [&](const JobFile& jf, MpiBackend& b) { return validate_loaded(f, jf, &b); });
#endif
  }
  return validate_loaded(f, load_job_or_usage_error(f.job_file), nullptr);
}

CommandRegistrar register_validate(35, [](Command& root, int& exit_code) {
  auto f = std::make_shared<ValidateFlags>();
  Command* cmd = root.add_subcommand(
      "validate",
      "Monte-Carlo validation of a gain set on held-out draws of a job's uncertainty, beside "
      "the job's base gains (exit 0: no run failed and not worse than the base, 1: otherwise)");
  cmd->footer(
      "A failure is a run that diverged or whose solver failed, that drew currents the motors "
      "cannot give (a rotor speed outside [0, w_max]) for more than [validation] "
      "max_infeasible_fraction of the flight (default 1 %), or, for PC, whose drawn true mass "
      "breaks Theorem 1 ([validation] theorem1); the failure probability is reported with its "
      "one-sided 95 % Clopper-Pearson upper bound. The job's base gains fly the same draws; "
      "gains with a higher median L or more failures than the base are worse than it. Without "
      "[uncertainty] the job's scenarios run under the paper's perturbation with fresh noise "
      "seeds. Writes DIR/validation.json and a self-contained DIR/validation.html; every failed "
      "run is listed with its reasons and the `quadtune simulate --job ... --validation-run I` "
      "command that reproduces it. See docs/jobs.md#validation.");
  cmd->add_option("gains", f->gains_file,
                  "gain-set JSON (e.g. a tuning run's best.json), or for a px4 job a "
                  "QGroundControl .params file")
      ->required();
  cmd->add_option("--job", f->job_file, "the job file whose scenarios and uncertainty to draw from")
      ->required();
  cmd->add_option("--runs", f->runs, "number of runs (default: the job's [validation] runs, 200)");
  cmd->add_option("--seed", f->seed,
                  "seed of the held-out draws (default: [validation] seed, else the "
                  "uncertainty seed + 1)");
  cmd->add_option("--out", f->out, "output directory (created)")->capture_default_str();
  cmd->add_option("--threads", f->threads,
                  "worker threads (default: all cores); results do not depend on it");
  add_simd_flag(cmd, &f->simd);
  add_mpi_flags(cmd, &f->mpi);
  // A validation's chunks are lane batches (8 x the rank's threads runs), not pairs.
  cmd->remove_option("--mpi-chunk");
  cmd->add_flag("--quiet", f->quiet, "no progress on stderr");
  cmd->add_flag("--json", f->json, "print the summary as one JSON object");
  cmd->callback([f, cmd, &exit_code] {
    f->runs_given = cmd->count("--runs") > 0;
    f->seed_given = cmd->count("--seed") > 0;
    exit_code = run_validate(*f);
  });
});

}  // namespace
}  // namespace quadtune::app
