// The overnight service's commands: submit, status, cancel, worker, results (docs/service.md).
// They share the state directory (--state) and the way store failures end the process:
// (app/exit_codes.hpp):
//   exit 1  the store cannot be used (missing, not a job store, damaged, unreadable), or the
//           job asked for does not exist / has nothing to show
//   exit 2  bad input (flags, an invalid job file: the same message and code as `tune`)
//   exit 75 the store is locked by another process (EX_TEMPFAIL: try again; nothing changed)
//   exit 130 / 143  a worker stopped by SIGINT / SIGTERM (its job checkpointed and re-queued)
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "app/exit_codes.hpp"
#include "app/flag_errors.hpp"
#include "app/job_loading.hpp"
#include "app/mpi_flags.hpp"
#if QUADTUNE_MPI
#include "app/mpi_session.hpp"
#endif
#include "app/progress.hpp"
#include "app/simd_flag.hpp"
#include "app/stop_signal.hpp"
#include "service/job_store.hpp"
#include "service/job_view.hpp"
#include "service/state_dir.hpp"
#include "service/worker.hpp"
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/robust/validation.hpp"
#include "tuner/jobs/gain_export.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune::app {
namespace {

namespace fs = std::filesystem;

constexpr int kExitStore = exit_code(ExitCode::Failed);

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

fs::path resolve_state_dir(const std::string& flag) {
  return fs::absolute(flag.empty() ? default_state_dir() : fs::path(flag));
}

// Runs a command body, turning the store's failures into a sentence and an exit code.
template <class F>
int with_store_errors(F&& body) {
  try {
    return body();
  } catch (const JobStoreError& e) {  // JobStoreLocked: 75
    std::cerr << "quadtune: error: " << e.what() << "\n";
    return exit_code_for(e);
  } catch (const StateDirError& e) {
    std::cerr << "quadtune: error: " << e.what() << "; pass --state DIR\n";
    return exit_code_for(e);
  }
}

std::string fmt_cost(std::optional<double> c) {
  if (!c) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", *c);
  return buf;
}

std::string fmt_time(double unix_s) {
  if (unix_s <= 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

std::string progress_of(const JobRecord& j) {
  if (j.status == JobStatus::Queued || (j.progress_evaluations == 0 && !j.best_cost)) return "-";
  std::string s = std::to_string(j.progress_evaluations);
  if (j.planned_evaluations > 0) s += "/" + std::to_string(j.planned_evaluations);
  return s;
}

std::string opt_duration(std::optional<double> s) { return s ? format_duration(*s) : "-"; }

/// The job with its validation's verdict first (null until a finished run carries one):
/// whether to fly its gains is what a reader of a finished job needs before the rest.
nlohmann::ordered_json job_json(const JobRecord& j, double now, bool with_text) {
  nlohmann::ordered_json o;
  o["validation"] = nlohmann::ordered_json::parse(job_validation_json(j).dump());
  const nlohmann::json record = job_record_json(j, now);
  for (const auto& [k, v] : record.items()) o[k] = nlohmann::ordered_json::parse(v.dump());
  if (with_text) o["job_toml"] = j.job_toml;
  return o;
}

std::string no_such_job(const JobStore& store, std::int64_t id) {
  return store.path().string() + ": no job " + std::to_string(id);
}

// --- submit ------------------------------------------------------------------------------

struct SubmitFlags {
  std::string job_file;
  int priority = 0;
  std::string name;
  std::string state;
};

int run_submit(const SubmitFlags& f) {
  // Exactly the validation `tune` does, so that a job that is queued can run.
  const JobFile jf = load_job_or_usage_error(f.job_file);
  const JobSpec& job = jf.spec;
  const std::string name = f.name.empty() ? job.name : f.name;
  const fs::path file = fs::absolute(f.job_file).lexically_normal();
  return with_store_errors([&] {
    const fs::path state = resolve_state_dir(f.state);
    auto store = JobStore::open(job_store_path(state));
    const auto id =
        store.submit(name, jf.text, f.priority, {file.string(), file.parent_path().string()});
    std::cout << id << "\n";
    std::cerr << "quadtune submit: job " << id << " '" << name << "' queued (priority "
              << f.priority << ") in " << store.path().string() << "\n";
    return 0;
  });
}

// --- status ------------------------------------------------------------------------------

struct StatusFlags {
  std::int64_t id = 0;
  bool json = false;
  std::string state;
};

void print_table(const std::vector<JobRecord>& jobs, double now) {
  std::size_t w = 4;
  for (const auto& j : jobs) w = std::max(w, j.name.size());
  w = std::min<std::size_t>(w, 32);
  std::printf("%4s  %-*s  %-9s  %11s  %11s  %8s  %7s\n", "id", static_cast<int>(w), "name",
              "status", "evaluations", "best L", "elapsed", "ETA");
  for (const auto& j : jobs) {
    std::string status(job_status_name(j.status));
    if (j.status == JobStatus::Running && j.cancel_requested) status = "stopping";
    std::printf("%4lld  %-*.*s  %-9s  %11s  %11s  %8s  %7s\n", static_cast<long long>(j.id),
                static_cast<int>(w), static_cast<int>(w), j.name.c_str(), status.c_str(),
                progress_of(j).c_str(), fmt_cost(j.best_cost).c_str(),
                opt_duration(job_elapsed_s(j, now)).c_str(), opt_duration(job_eta_s(j, now)).c_str());
  }
}

/// The validation's verdict of a finished job, its figures and warnings (nothing before).
void print_verdict(const JobRecord& j) {
  const auto v = job_validation_verdict(j);
  if (!v) return;
  for (const std::string& l : verdict_lines(*v, "  validation   ", std::string(15, ' '), "  "))
    std::cout << l << "\n";
}

void print_detail(const JobRecord& j, int max_attempts, double now) {
  std::cout << "job " << j.id << " '" << j.name << "'\n";
  print_verdict(j);
  std::cout << "  status       " << job_status_name(j.status);
  if (j.status == JobStatus::Running) {
    std::cout << " on worker " << j.worker_id << " (lease expires in "
              << format_duration(std::max(0.0, j.lease_expires_at - now)) << ")";
  }
  std::cout << "\n";
  if (j.cancel_requested && j.status == JobStatus::Running) {
    std::cout << "  cancel       requested; it stops after its current batch\n";
  }
  std::cout << "  priority     " << j.priority << "\n"
            << "  attempts     " << j.attempts << " of " << max_attempts << "\n"
            << "  submitted    " << fmt_time(j.created_at)
            << (j.job_file.empty() ? "" : " from " + j.job_file) << "\n"
            << "  started      " << fmt_time(j.started_at) << "\n"
            << "  finished     " << fmt_time(j.finished_at) << "\n"
            << "  elapsed      " << opt_duration(job_elapsed_s(j, now)) << "\n"
            << "  evaluations  " << progress_of(j) << "\n"
            << "  best L       " << fmt_cost(j.best_cost) << "\n";
  if (j.status == JobStatus::Running) {
    std::cout << "  ETA          " << opt_duration(job_eta_s(j, now)) << "\n";
  }
  std::cout << "  result dir   " << (j.result_dir.empty() ? "-" : j.result_dir) << "\n";
  if (!j.error.empty()) std::cout << "  error        " << j.error << "\n";
}

int run_status(const StatusFlags& f) {
  return with_store_errors([&] {
    const fs::path file = job_store_path(resolve_state_dir(f.state));
    const double now = unix_now();
    if (!fs::exists(file) && f.id == 0) {
      if (f.json) {
        std::cout << "[]\n";
      } else {
        std::cout << "no jobs (no job store at " << file.string() << " yet)\n";
      }
      return 0;
    }
    auto store = JobStore::open(file, false);
    if (f.id != 0) {
      const auto job = store.get(f.id);
      if (!job) {
        std::cerr << "quadtune: error: " << no_such_job(store, f.id) << "\n";
        return kExitStore;
      }
      if (f.json) {
        std::cout << job_json(*job, now, true).dump(2) << "\n";
      } else {
        print_detail(*job, store.max_attempts(), now);
      }
      return 0;
    }
    const auto jobs = store.list();
    if (f.json) {
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      for (const auto& j : jobs) a.push_back(job_json(j, now, false));
      std::cout << a.dump(2) << "\n";
    } else if (jobs.empty()) {
      std::cout << "no jobs in " << file.string() << "\n";
    } else {
      print_table(jobs, now);
    }
    return 0;
  });
}

// --- cancel ------------------------------------------------------------------------------

struct CancelFlags {
  std::int64_t id = 0;
  std::string state;
};

int run_cancel(const CancelFlags& f) {
  return with_store_errors([&] {
    auto store = JobStore::open(job_store_path(resolve_state_dir(f.state)), false);
    const CancelResult r = store.request_cancel(f.id);
    switch (r.outcome) {
      case CancelOutcome::Cancelled:
      case CancelOutcome::StopRequested:
        std::cout << "quadtune cancel: " << r.message << "\n";
        return 0;
      case CancelOutcome::AlreadyFinished:
        std::cerr << "quadtune cancel: " << r.message << "; nothing to cancel\n";
        return kExitStore;
      case CancelOutcome::NoSuchJob: break;
    }
    std::cerr << "quadtune: error: " << no_such_job(store, f.id) << "\n";
    return kExitStore;
  });
}

// --- worker ------------------------------------------------------------------------------

struct WorkerFlags {
  int threads = 0;
  bool once = false;
  bool watch = false;
  std::string state;
  double lease = 30.0;
  double poll = 5.0;
  int max_attempts = 3;
  std::string simd;
  MpiFlags mpi;
};

int run_worker_command(const WorkerFlags& f) {
  apply_simd_flag(f.simd);
  WorkerOptions o;
  o.threads = f.threads;
  o.mode = f.once ? WorkerMode::Once : f.watch ? WorkerMode::Watch : WorkerMode::UntilEmpty;
  o.lease_s = f.lease;
  o.poll_s = f.poll;
  o.max_attempts = f.max_attempts;
  if (auto e = o.validate()) throw UsageError(*e);
  if (f.mpi.on) check_mpi_usable("worker", f.mpi);
  // On every rank: mpirun passes SIGINT/SIGTERM to all of them, and the other ranks must wait
  // for rank 0 to checkpoint and re-queue the job rather than die under it.
  install_stop_handlers();
  o.should_stop = [] { return stop_requested(); };
  o.log = [](const std::string& line) {
    std::fprintf(stderr, "[%s] %s\n", fmt_time(unix_now()).c_str(), line.c_str());
    std::fflush(stderr);
  };
  // Rank 0 alone opens the store and claims jobs; every job it runs is spread over the ranks.
  auto work = [&](SimulationBackend* backend, ValidationExecutor* validation) {
    return with_store_errors([&] {
      o.state_dir = resolve_state_dir(f.state);
      o.backend = backend;
      o.validation_executor = validation;
      const WorkerSummary s = run_worker(o);
      if (s.stopped && stop_signal() != 0) return 128 + stop_signal();
      return 0;
    });
  };
#if QUADTUNE_MPI
  if (f.mpi.on) return run_mpi_ranks(f.mpi, f.threads, [&](MpiBackend& b) { return work(&b, &b); });
#endif
  return work(nullptr, nullptr);
}

// --- results -----------------------------------------------------------------------------

struct ResultsFlags {
  std::int64_t id = 0;
  std::string format;
  std::string state;
  bool force = false;
};

int run_results(const ResultsFlags& f) {
  std::optional<ExportFormat> fmt;
  if (!f.format.empty()) {
    fmt = parse_flag("--export", f.format, export_format_table());
  }
  return with_store_errors([&] {
    auto store = JobStore::open(job_store_path(resolve_state_dir(f.state)), false);
    const auto job = store.get(f.id);
    if (!job) {
      std::cerr << "quadtune: error: " << no_such_job(store, f.id) << "\n";
      return kExitStore;
    }
    const std::string label = "job " + std::to_string(job->id) + " '" + job->name + "'";
    const fs::path dir = job->result_dir;
    const fs::path best = dir / "best.json";
    const bool finished = job->status == JobStatus::Done && !dir.empty() && fs::exists(best);
    if (fmt) {
      if (!finished) {
        std::cerr << "quadtune: error: " << label << " is " << job_status_name(job->status)
                  << ": no tuned gains to export"
                  << (dir.empty() ? "" : " (no " + best.string() + ")") << "\n";
        return kExitStore;
      }
      try {
        // As `quadtune export` does: the verdict in the file, a refused set only with --force.
        ExportSource src = read_export_source(best);
        if (auto refusal = export_refusal(src.validation, best.string()); refusal && !f.force) {
          std::cerr << "quadtune results: refused: " << *refusal << "\n";
          return kExitStore;
        }
        src.validation.forced = f.force;
        // As `export` writes it: a px4 run's tuned parameters only (not every one PX4 holds),
        // with the job and which rows in the header.
        std::cout << export_gain_set(src.gains, *fmt, export_options_for(src));
      } catch (const GainSetError& e) {
        std::cerr << "quadtune: error: " << e.what() << "\n";
        return kExitStore;
      }
      return 0;
    }
    std::cout << label << ": " << job_status_name(job->status) << "\n";
    if (finished) print_verdict(*job);
    if (dir.empty()) {
      std::cout << "  no outputs yet (it has not started)\n";
      return 0;
    }
    if (finished) {
      std::ifstream in(best);
      const auto j = nlohmann::json::parse(in, nullptr, false);
      const double cost = j.value("cost", 0.0), base = j.value("base_cost", 0.0);
      std::cout << "  best L       " << fmt_cost(cost) << "  (base gains: " << fmt_cost(base);
      if (base > 0) std::cout << ", " << fmt_cost(100.0 * (base - cost) / base) << " % lower";
      std::cout << ")\n"
                << "  evaluations  " << j.value("evaluations", 0L) << "\n"
                << "  results      " << best.string() << "  (tuned gains; use with "
                << "quadtune simulate --gains, or quadtune results " << job->id
                << " --export cpp)\n";
    } else {
      std::cout << "  best L       " << fmt_cost(job->best_cost) << " (so far; no best.json: "
                << "the run has not finished)\n"
                << "  outputs      " << dir.string() << "\n";
      if (fs::exists(dir / "checkpoint.json")) {
        std::cout << "  checkpoint   " << (dir / "checkpoint.json").string() << "\n";
      }
    }
    std::cout << "               " << (dir / "history.csv").string() << ", "
              << (dir / "summary.json").string() << ", " << (dir / "tune.log").string() << "\n";
    if (!job->error.empty()) std::cout << "  error        " << job->error << "\n";
    return 0;
  });
}

// --- registration ------------------------------------------------------------------------

constexpr const char* kStateHelp =
    "state directory (default: $XDG_DATA_HOME/quadtune or ~/.local/share/quadtune)";

CommandRegistrar submit_reg(50, [](Command& root, int& exit_code) {
  auto f = std::make_shared<SubmitFlags>();
  Command* cmd = root.add_subcommand(
      "submit",
      "Queue a tuning job for the workers (checked exactly as `tune` does); prints its id");
  cmd->add_option("job", f->job_file, "job file, e.g. data/jobs/quick-pc-p2p.toml")->required();
  cmd->add_option("--priority", f->priority, "higher runs first (default 0); ties: oldest first");
  Option* name = cmd->add_option(
      "--name", f->name, "name in the queue and in the run's folder (default: the job's `name`)");
  cmd->add_option("--state", f->state, kStateHelp);
  cmd->callback([f, name, &exit_code] {
    if (name->count() > 0 && f->name.empty()) throw UsageError("--name is empty");
    exit_code = run_submit(*f);
  });
});

CommandRegistrar status_reg(51, [](Command& root, int& exit_code) {
  auto f = std::make_shared<StatusFlags>();
  Command* cmd = root.add_subcommand(
      "status", "List the queued, running and finished jobs, or show one job in detail");
  cmd->add_option("id", f->id, "a job id: every field, result directory and error")
      ->check_positive_number();
  cmd->add_flag("--json", f->json, "print JSON (an array of jobs, or one job with its text)");
  cmd->add_option("--state", f->state, kStateHelp);
  cmd->callback([f, &exit_code] { exit_code = run_status(*f); });
});

CommandRegistrar cancel_reg(52, [](Command& root, int& exit_code) {
  auto f = std::make_shared<CancelFlags>();
  Command* cmd = root.add_subcommand(
      "cancel", "Cancel a job: a queued one at once, a running one after its batch in flight "
                "(with a checkpoint)");
  cmd->add_option("id", f->id, "job id")->required()->check_positive_number();
  cmd->add_option("--state", f->state, kStateHelp);
  cmd->callback([f, &exit_code] { exit_code = run_cancel(*f); });
});

CommandRegistrar worker_reg(53, [](Command& root, int& exit_code) {
  auto f = std::make_shared<WorkerFlags>();
  Command* cmd = root.add_subcommand(
      "worker",
      "Run queued jobs (priority, then age) until the queue is empty; resumes a dead worker's "
      "job from its checkpoint; SIGINT/SIGTERM checkpoint and re-queue the running job");
  cmd->add_option("--threads", f->threads, "evaluation threads per job (default: all cores)");
  add_simd_flag(cmd, &f->simd);
  auto* once = cmd->add_flag("--once", f->once, "run one job, then exit");
  auto* watch = cmd->add_flag("--watch", f->watch, "never exit: wait for new jobs (see --poll)");
  once->excludes(watch);
  cmd->add_option("--state", f->state, kStateHelp);
  cmd->add_option("--lease", f->lease,
                  "lease [s]: renewed every third of it; a dead worker's job is taken back "
                  "once it runs out")
      ->capture_default_str();
  cmd->add_option("--poll", f->poll, "seconds between looks at an empty queue with --watch")
      ->capture_default_str();
  cmd->add_option("--max-attempts", f->max_attempts,
                  "expired leases (dead workers) before a job is failed")
      ->capture_default_str();
  add_mpi_flags(cmd, &f->mpi);
  cmd->callback([f, &exit_code] { exit_code = run_worker_command(*f); });
});

CommandRegistrar results_reg(54, [](Command& root, int& exit_code) {
  auto f = std::make_shared<ResultsFlags>();
  Command* cmd = root.add_subcommand(
      "results",
      "A job's validation verdict against its base gains, where its outputs are and its best "
      "cost L; --export prints the tuned gains");
  cmd->add_option("id", f->id, "job id")->required()->check_positive_number();
  cmd->add_option("--export", f->format,
                  "print the tuned gain set as json | csv | yaml | cpp | ros2 | matlab (ros2: node "
                  "quadtune_controller), its validation's verdict in the header; refused (exit 1) "
                  "when the validation failed or the set is worse than its base gains");
  cmd->add_flag("--force", f->force,
                "--export a set its validation refuses (the warning goes into the file)");
  cmd->add_option("--state", f->state, kStateHelp);
  cmd->callback([f, &exit_code] { exit_code = run_results(*f); });
});

}  // namespace
}  // namespace quadtune::app
