#include "service/worker.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "service/job_store.hpp"
#include "service/state_dir.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/run_directory.hpp"
#include "tuner/jobs/pareto_run.hpp"
#include "tuner/jobs/tune_run.hpp"

namespace quadtune {

namespace fs = std::filesystem;

namespace {

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::string default_worker_id() {
  std::array<char, 256> host{};
  if (gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  const auto ms = static_cast<long long>(unix_now() * 1000.0);
  return std::string(host.data()) + ":" + std::to_string(getpid()) + ":" + std::to_string(ms);
}

std::string format_cost(std::optional<double> c) {
  if (!c) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", *c);
  return buf;
}

std::string job_label(const JobRecord& j) {
  return "job " + std::to_string(j.id) + " '" + j.name + "'";
}

// Sleeps about `seconds`, waking early when the caller wants to stop.
void interruptible_sleep(double seconds, const std::function<bool()>& stop) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (stop && stop()) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// A lock held by another process only delays a write; a worker must still record how a job
// ended, so such writes are retried for a while (each try already waits busy_timeout_ms).
template <class F>
auto retry_locked(F&& f, const std::function<void(const std::string&)>& say) -> decltype(f()) {
  for (int attempt = 1;; ++attempt) {
    try {
      return f();
    } catch (const JobStoreLocked& e) {
      if (attempt >= 6) throw;
      say(std::string(e.what()) + " (retrying)");
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  }
}

// flock on <state>/locks/<id>.lock: one process per output directory. The kernel drops it
// when its holder dies, so a killed worker never leaves it behind.
class DirLock {
 public:
  explicit DirLock(const fs::path& file) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw std::runtime_error(file.string() + ": cannot create the run's lock file");
    }
  }
  ~DirLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  bool try_lock() { return ::flock(fd_, LOCK_EX | LOCK_NB) == 0; }

 private:
  int fd_ = -1;
};

// Renews the lease every lease/3 on its own connection (a JobStore is one thread's). A
// refused renewal means another worker owns the job now: lost() turns true and stays so.
class Heartbeat {
 public:
  Heartbeat(fs::path file, JobStoreOptions store_options, std::int64_t id, std::string worker_id,
            double lease_s, std::function<void(const std::string&)> say)
      : file_(std::move(file)), store_options_(std::move(store_options)), id_(id),
        worker_id_(std::move(worker_id)), lease_s_(lease_s), say_(std::move(say)),
        thread_([this] { loop(); }) {}
  ~Heartbeat() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

  bool lost() const { return lost_.load(); }
  void mark_lost() { lost_.store(true); }

 private:
  void loop() {
    std::optional<JobStore> store;
    const auto period = std::chrono::duration<double>(lease_s_ / 3.0);
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, period, [this] { return stopping_; })) {
      lock.unlock();
      try {
        if (!store) store.emplace(JobStore::open(file_, false, store_options_));
        if (!store->renew_lease(id_, worker_id_, lease_s_)) {
          say_("job " + std::to_string(id_) +
               ": lease renewal refused (the job was taken back); stopping it after this batch");
          lost_.store(true);
          return;
        }
      } catch (const std::exception& e) {
        // Keep trying: the lease lasts three periods.
        say_("job " + std::to_string(id_) + ": heartbeat failed: " + e.what());
      }
      lock.lock();
    }
  }

  fs::path file_;
  JobStoreOptions store_options_;
  std::int64_t id_;
  std::string worker_id_;
  double lease_s_;
  std::function<void(const std::string&)> say_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::atomic<bool> lost_{false};
  std::thread thread_;  // last: started once everything it reads exists
};

enum class Outcome { Done, Failed, Cancelled, Requeued, Lost };

class JobRunner {
 public:
  JobRunner(const WorkerOptions& o, JobStore& store, const JobStoreOptions& store_options,
            std::string worker_id, std::function<void(const std::string&)> say)
      : o_(o), store_(store), store_options_(store_options), worker_id_(std::move(worker_id)),
        say_(std::move(say)) {}

  Outcome run(const JobRecord& job) {
    const fs::path dir = job_run_dir(o_.state_dir, job.id, job.name);
    std::error_code ec;
    fs::create_directories(dir.parent_path(), ec);
    Heartbeat heartbeat(store_.path(), store_options_, job.id, worker_id_, o_.lease_s, say_);
    retry_locked([&] { store_.set_result_dir(job.id, dir.string()); }, say_);

    std::optional<DirLock> dir_lock;
    try {
      const fs::path locks = o_.state_dir / "locks";
      fs::create_directories(locks);
      dir_lock.emplace(locks / (std::to_string(job.id) + ".lock"));
    } catch (const std::exception& e) {
      return fail(job, dir, e.what());
    }
    // A worker that lost this job may still be finishing its batch in the directory.
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::duration<double>(std::max(o_.lease_s, 1.0));
    while (!dir_lock->try_lock()) {
      if (heartbeat.lost()) return Outcome::Lost;
      if (std::chrono::steady_clock::now() > give_up || (o_.should_stop && o_.should_stop())) {
        say_(job_label(job) + ": " + dir.string() +
             " is still in use by another process; re-queued");
        return requeue(job);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }

    try {
      return run_locked(job, dir, heartbeat);
    } catch (const JobStoreError&) {
      throw;  // the store itself is broken: the worker cannot go on
    } catch (const std::exception& e) {
      if (heartbeat.lost()) return lost(job);
      return fail(job, dir, e.what());
    } catch (...) {
      if (heartbeat.lost()) return lost(job);
      return fail(job, dir, "unknown exception");
    }
  }

 private:
  enum class StopCause { None, Signal, Cancel, Lost };

  Outcome run_locked(const JobRecord& job, const fs::path& dir, Heartbeat& heartbeat) {
    if (fs::exists(dir / "best.json")) return already_finished(job, dir);
    const bool resume = fs::exists(EvaluationLog::checkpoint_file(dir));
    if (!resume && fs::exists(dir)) {
      // Started but died before its first checkpoint: nothing worth keeping, and
      // run_tuning_job refuses a non-empty directory without resume.
      fs::remove_all(dir);
    }
    const std::string origin =
        job.job_file.empty() ? "job " + std::to_string(job.id) : job.job_file;
    const JobSpec spec = parse_job_text(job.job_toml, origin, job.base_dir);

    say_(job_label(job) + ": " + (resume ? "resuming from the checkpoint in " : "running in ") +
         dir.string() + " (attempt " + std::to_string(job.attempts) + ")");

    StopCause cause = StopCause::None;
    std::mutex store_mutex;  // the callbacks share the worker's connection
    auto last_cancel_poll = std::chrono::steady_clock::time_point{};
    auto last_progress = std::chrono::steady_clock::time_point{};
    auto last_progress_log = std::chrono::steady_clock::now();
    JobProgressReport latest;

    TuneOptions t;
    t.threads = o_.threads;
    t.resume = resume;
    t.out = dir;
    t.log_to_file = true;
    t.backend = o_.backend;
    t.validation_executor = o_.validation_executor;
    t.should_stop = [&] {
      if (cause != StopCause::None) return true;
      if (heartbeat.lost()) {
        cause = StopCause::Lost;
      } else if (o_.should_stop && o_.should_stop()) {
        cause = StopCause::Signal;
      } else {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_cancel_poll >= std::chrono::duration<double>(o_.cancel_poll_interval_s)) {
          last_cancel_poll = now;
          std::lock_guard<std::mutex> lock(store_mutex);
          try {
            if (store_.is_cancel_requested(job.id)) cause = StopCause::Cancel;
          } catch (const JobStoreLocked&) {
            // Look again at the next batch.
          }
        }
      }
      return cause != StopCause::None;
    };
    t.on_progress = [&](const TuneProgress& p) {
      latest.evaluations = p.evaluations;
      latest.best_cost = p.best;
      latest.planned_evaluations = p.planned_evaluations;
      latest.eta_s = p.eta_s >= 0 ? std::optional<double>(p.eta_s) : std::nullopt;
      const auto now = std::chrono::steady_clock::now();
      if (now - last_progress >= std::chrono::duration<double>(o_.progress_interval_s)) {
        last_progress = now;
        std::lock_guard<std::mutex> lock(store_mutex);
        try {
          if (!store_.update_progress(job.id, worker_id_, latest)) heartbeat.mark_lost();
        } catch (const JobStoreLocked&) {
          // Progress is advisory; the next batch writes it again.
        }
      }
      if (now - last_progress_log >= std::chrono::duration<double>(o_.progress_log_interval_s)) {
        last_progress_log = now;
        std::ostringstream line;
        line << job_label(job) << ": " << p.evaluations;
        if (p.planned_evaluations > 0) line << "/" << p.planned_evaluations;
        if (p.hypervolume)
          line << " evaluations, front of " << p.front_size << ", hypervolume " << format_cost(*p.hypervolume);
        else
          line << " evaluations, best L " << format_cost(p.best);
        line << (p.replaying ? " (replaying the checkpoint)" : "");
        say_(line.str());
      }
    };

    const TuneResult r = run_any_job(spec, job.job_toml, t);  // a Pareto job writes its front too
    if (heartbeat.lost() || cause == StopCause::Lost) return lost(job);

    if (resume) {
      say_(job_label(job) + ": replayed " + std::to_string(r.replayed_batches) +
           " logged batches from the checkpoint");
    }
    if (r.interrupted) {
      const std::string where = "after " + std::to_string(r.optimizer.evaluations) +
                                " evaluations (best L " + format_cost(r.optimizer.best_cost) +
                                "); checkpoint in " + dir.string();
      if (cause == StopCause::Cancel) {
        return finish(job, JobStatus::Cancelled, dir, "cancelled while running, " + where);
      }
      say_(job_label(job) + ": stopped " + where);
      return requeue(job);
    }

    latest.evaluations = r.optimizer.evaluations;
    latest.best_cost = r.optimizer.best_cost;
    latest.eta_s = 0.0;
    retry_locked([&] { return store_.update_progress(job.id, worker_id_, latest); }, say_);
    return finish(job, JobStatus::Done, dir, "");
  }

  // The previous worker wrote best.json and died before recording it.
  Outcome already_finished(const JobRecord& job, const fs::path& dir) {
    nlohmann::json best;
    try {
      best = read_best_json(dir);
    } catch (const std::exception&) {
      // An unreadable best.json still marks the job done: its run finished.
    }
    JobProgressReport report;
    if (best.is_object() && best.contains("cost") && best["cost"].is_number()) {
      report.best_cost = best["cost"].get<double>();
      report.evaluations = best.value("evaluations", 0L);
    }
    say_(job_label(job) + ": " + (dir / "best.json").string() +
         " exists (its run finished before its worker could record it); marking it done");
    retry_locked([&] { return store_.update_progress(job.id, worker_id_, report); }, say_);
    return finish(job, JobStatus::Done, dir, "");
  }

  Outcome finish(const JobRecord& job, JobStatus status, const fs::path& dir,
                 const std::string& error) {
    const bool ours = retry_locked(
        [&] { return store_.finish(job.id, worker_id_, status, dir.string(), error); }, say_);
    if (!ours) return lost(job);
    say_(job_label(job) + ": " + std::string(job_status_name(status)) +
         (error.empty() ? "" : " (" + error + ")"));
    switch (status) {
      case JobStatus::Done: return Outcome::Done;
      case JobStatus::Cancelled: return Outcome::Cancelled;
      default: return Outcome::Failed;
    }
  }

  Outcome fail(const JobRecord& job, const fs::path& dir, const std::string& error) {
    return finish(job, JobStatus::Failed, dir, error);
  }

  Outcome requeue(const JobRecord& job) {
    const bool ours = retry_locked([&] { return store_.requeue(job.id, worker_id_); }, say_);
    if (!ours) return lost(job);
    say_(job_label(job) + ": re-queued");
    return Outcome::Requeued;
  }

  Outcome lost(const JobRecord& job) {
    say_(job_label(job) + ": no longer this worker's (lease lost); its result is left to the "
                          "new owner");
    return Outcome::Lost;
  }

  const WorkerOptions& o_;
  JobStore& store_;
  const JobStoreOptions& store_options_;
  std::string worker_id_;
  std::function<void(const std::string&)> say_;
};

const char* mode_name(WorkerMode m) {
  switch (m) {
    case WorkerMode::Once: return "once";
    case WorkerMode::UntilEmpty: return "until the queue is empty";
    case WorkerMode::Watch: return "watch";
  }
  return "?";
}

}  // namespace

std::optional<std::string> WorkerOptions::validate() const {
  auto positive = [](const char* name, double v) -> std::optional<std::string> {
    if (v > 0.0 && std::isfinite(v)) return std::nullopt;
    std::ostringstream os;
    os << "worker." << name << " = " << v << ": must be positive";
    return os.str();
  };
  if (threads < 0) {
    return "worker.threads = " + std::to_string(threads) + ": must be at least 0 (0 = all cores)";
  }
  if (auto e = positive("lease_s", lease_s)) return e;
  if (auto e = positive("poll_s", poll_s)) return e;
  if (auto e = positive("progress_interval_s", progress_interval_s)) return e;
  if (auto e = positive("cancel_poll_interval_s", cancel_poll_interval_s)) return e;
  if (auto e = positive("progress_log_interval_s", progress_log_interval_s)) return e;
  JobStoreOptions so;
  so.max_attempts = max_attempts;
  so.busy_timeout_ms = busy_timeout_ms;
  return so.validate();
}

fs::path job_run_dir(const fs::path& state_dir, std::int64_t id, const std::string& name) {
  std::string safe;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    safe.push_back(ok ? c : '_');
  }
  return state_dir / "runs" / (std::to_string(id) + "-" + safe);
}

WorkerSummary run_worker(const WorkerOptions& options) {
  if (auto e = options.validate()) throw std::invalid_argument(*e);
  WorkerOptions o = options;
  if (o.state_dir.empty()) o.state_dir = default_state_dir();
  const std::string id = o.worker_id.empty() ? default_worker_id() : o.worker_id;
  const std::function<void(const std::string&)> say = [&](const std::string& line) {
    if (o.log) o.log("worker " + id + ": " + line);
  };
  const auto stop = [&] { return o.should_stop && o.should_stop(); };
  const double retry_s = std::max(o.poll_s, 1.0);

  JobStoreOptions so;
  so.max_attempts = o.max_attempts;
  so.busy_timeout_ms = o.busy_timeout_ms;
  so.clock = o.clock;
  const fs::path file = job_store_path(o.state_dir);

  WorkerSummary summary;
  std::optional<JobStore> store;
  while (!store) {
    if (stop()) {
      summary.stopped = true;
      return summary;
    }
    try {
      store.emplace(JobStore::open(file, true, so));
    } catch (const JobStoreLocked& e) {
      say(std::string(e.what()) + " (retrying)");
      interruptible_sleep(retry_s, stop);
    }
  }
  char lease[32];
  std::snprintf(lease, sizeof lease, "%g", o.lease_s);
  say("started on " + file.string() + " (" + mode_name(o.mode) + ", threads " +
      (o.threads > 0 ? std::to_string(o.threads) : std::string("all cores")) + ", lease " +
      lease + " s)");

  JobRunner runner(o, *store, so, id, say);
  for (;;) {
    if (stop()) {
      summary.stopped = true;
      break;
    }
    std::optional<JobRecord> job;
    try {
      job = store->claim_next(id, o.lease_s);
    } catch (const JobStoreLocked& e) {
      say(std::string(e.what()) + " (retrying)");
      interruptible_sleep(retry_s, stop);
      continue;
    }
    if (!job) {
      if (o.mode != WorkerMode::Watch) {
        say("the queue is empty");
        break;
      }
      interruptible_sleep(o.poll_s, stop);
      continue;
    }
    say("claimed job " + std::to_string(job->id) + " '" + job->name + "' (priority " +
        std::to_string(job->priority) + ", attempt " + std::to_string(job->attempts) + " of " +
        std::to_string(store->max_attempts()) + ")");
    switch (runner.run(*job)) {
      case Outcome::Done: ++summary.done; break;
      case Outcome::Failed: ++summary.failed; break;
      case Outcome::Cancelled: ++summary.cancelled; break;
      case Outcome::Requeued: ++summary.requeued; break;
      case Outcome::Lost: ++summary.lost; break;
    }
    if (o.mode == WorkerMode::Once) break;
  }
  if (stop()) summary.stopped = true;
  say("exiting: " + std::to_string(summary.done) + " done, " + std::to_string(summary.failed) +
      " failed, " + std::to_string(summary.cancelled) + " cancelled, " +
      std::to_string(summary.requeued) + " re-queued, " + std::to_string(summary.lost) +
      " lost" + (summary.stopped ? " (asked to stop)" : ""));
  return summary;
}

}  // namespace quadtune
