#pragma once
// A job store with one job of every status, as the dashboard's tests read it: a queued job, a
// running one with history and a half-written evaluation log, a done one with best.json,
// history, validation and a log, a failed one and a cancelled one. Run directories hold
// files of the shapes tune writes (tuner/jobs/run_directory.hpp), made up but plausible.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/gain_set.hpp"
#include "job_builder.hpp"
#include "service/job_store.hpp"

namespace quadtune::testing {

/// A valid job file: PC on p2p from the paper's gains, `nests` nests of cuckoo search.
inline std::string dashboard_job_text(const std::string& name, int generations = 5) {
  return JobBuilder()
      .name(name)
      .seed(3)
      .free({"kp_x", "kd_x"})
      .task("p2p")
      .traj("T")
      .profile("paper")
      .algorithm("csa")
      .nests(5)
      .max_generations(generations)
      .toml();
}

/// Written to a temporary file and renamed, so a server reading it meanwhile (the browser
/// test rewrites a running job's files) sees the old or the new file, never half of one.
inline void write_text_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  const std::filesystem::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
  }
  std::filesystem::rename(tmp, p);
}

/// history.csv with `rows` batches of 10 evaluations, best falling from 50 towards 40.
inline void write_history(const std::filesystem::path& dir, long rows) {
  std::string text = "batch,generation,evaluations,best,median,elapsed_s\n";
  double best = 50.0;
  for (long b = 1; b <= rows; ++b) {
    if (b % 3 == 0) best = 40.0 + (best - 40.0) * 0.9;
    text += std::to_string(b) + "," + std::to_string(b / 2) + "," + std::to_string(10 * b) + "," +
            std::to_string(best) + "," + std::to_string(best + 5.0) + "," +
            std::to_string(0.1 * static_cast<double>(b)) + "\n";
  }
  write_text_file(dir / "history.csv", text);
}

/// evaluations.log with `rows` batches of costs 40 + b .. 49 + b (and a penalty in batch 1).
inline void write_evaluation_log(const std::filesystem::path& dir, long rows,
                                 bool half_written_tail = false) {
  std::string text;
  for (long b = 1; b <= rows; ++b) {
    text += "0123456789abcdef " + std::to_string(0.1 * static_cast<double>(b)) + " 10";
    for (int i = 0; i < 10; ++i) {
      const double c = b == 1 && i == 9 ? 1.5e6 : 40.0 + static_cast<double>(b) + i;
      text += " " + std::to_string(c);
    }
    text += "\n";
  }
  if (half_written_tail) text += "fedcba9876543210 9.9 10 41.0 42.0";
  write_text_file(dir / "evaluations.log", text);
}

inline nlohmann::json tuned_best_json(const std::string& job) {
  GainSet g = paper_gains(ControllerKind::PC);
  g.values[0] *= 1.5;  // kp_x
  g.values[3] *= 0.5;  // kd_x
  g.name = job + " (tuned)";
  nlohmann::json j = to_json(g);
  j["cost"] = 42.0;
  j["base_cost"] = 44.0;
  j["evaluations"] = 110;
  j["stop_reason"] = "max_generations";
  j["scenarios"] = nlohmann::json::array({{{"L", 42.0}, {"diverged", false}}});
  return j;
}

inline nlohmann::json validation_json() {
  return {{"runs", 200},          {"completed", 200},       {"failures", 1},
          {"failure_upper_95", 0.0235}, {"median_L", 79.9},  {"worst_L", 80.4},
          {"infeasible_fraction", 0.245}, {"seed", 2},
          {"histogram_L", {{"edges", {79.5, 79.8, 80.1, 80.4}}, {"counts", {20, 150, 30}}}}};
}

struct DashboardStore {
  std::filesystem::path file;
  std::int64_t queued = 0, running = 0, done = 0, failed = 0, cancelled = 0;
};

/// Fills `state` (a fresh directory) with the store and run directories above; the store's
/// clock is `t0`.
inline DashboardStore make_dashboard_store(const std::filesystem::path& state, double t0 = 1000.0) {
  namespace fs = std::filesystem;
  DashboardStore s;
  s.file = state / "jobs.sqlite3";
  double now = t0;
  JobStoreOptions o;
  o.clock = [&now] { return now; };
  auto store = JobStore::open(s.file, true, o);

  s.done = store.submit("tuned-one", dashboard_job_text("tuned-one"), 0, {"", state.string()});
  s.failed = store.submit("broken", dashboard_job_text("broken"), 0, {"", state.string()});
  s.cancelled = store.submit("dropped", dashboard_job_text("dropped"), 0, {"", state.string()});
  s.running = store.submit("in-flight", dashboard_job_text("in-flight", 50), 0, {"", state.string()});
  s.queued = store.submit("waiting", dashboard_job_text("waiting"), -1, {"", state.string()});

  const fs::path runs = state / "runs";
  // done: claim, write its outputs, finish
  auto job = store.claim_next("w1", 60);  // the oldest of the highest priority: tuned-one
  const fs::path done_dir = runs / (std::to_string(s.done) + "-tuned-one");
  store.set_result_dir(s.done, done_dir.string());
  write_history(done_dir, 11);
  write_evaluation_log(done_dir, 11);
  write_text_file(done_dir / "best.json", tuned_best_json("tuned-one").dump(2));
  write_text_file(done_dir / "validation.json", validation_json().dump(2));
  write_text_file(done_dir / "summary.json",
                  nlohmann::json{{"stop_sentence", "the generation limit of 5 was reached"}}.dump());
  write_text_file(done_dir / "tune.log", "[t] starting job 'tuned-one'\n[t] finished: best cost 42\n");
  now += 30;
  (void)store.finish(s.done, "w1", JobStatus::Done, "", "");

  // failed: claimed, fails on its own
  job = store.claim_next("w1", 60);
  now += 2;
  (void)store.finish(s.failed, "w1", JobStatus::Failed, "",
                     "tuning failed: the optimizer gave up (test)");

  // cancelled while queued
  (void)store.request_cancel(s.cancelled);

  // running: progress 40 of 110 evaluations, history of 4 batches, a log being written
  job = store.claim_next("w2", 60);
  (void)job;
  const fs::path run_dir = runs / (std::to_string(s.running) + "-in-flight");
  store.set_result_dir(s.running, run_dir.string());
  write_history(run_dir, 4);
  write_evaluation_log(run_dir, 4, true);
  write_text_file(run_dir / "tune.log", "[t] starting job 'in-flight'\n");
  now += 5;
  (void)store.update_progress(s.running, "w2", JobProgressReport{40, 43.5, 110, 12.0});
  return s;
}

}  // namespace quadtune::testing
