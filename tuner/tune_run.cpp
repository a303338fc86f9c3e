#include "tuner/tune_run.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include "core/run_summary.hpp"
#include "tuner/checkpoint.hpp"
#include "tuner/optimizer_registry.hpp"
#include "tuner/tuning_objective.hpp"

namespace quadtune {

namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json runs_json(const JobSpec& job, const std::vector<RunSummary>& runs) {
  nlohmann::json a = nlohmann::json::array();
  for (size_t i = 0; i < runs.size(); ++i) {
    nlohmann::json j = scenario_to_json(job.scenarios[i].scenario);
    j["label"] = job.scenarios[i].label;
    j["weight"] = job.scenarios[i].weight;
    j.update(summary_to_json(runs[i]));
    j.erase("wall_s");  // keep best.json a function of the job alone
    a.push_back(j);
  }
  return a;
}

}  // namespace

nlohmann::json best_json(const JobSpec& job, const TuneResult& r) {
  nlohmann::json j = to_json(r.best_gains);
  j["software"] = std::string("quadtune ") + QUADTUNE_VERSION;
  j["job"] = job.name;
  j["job_file"] = job.file.string();
  j["seed"] = job.seed;
  j["algorithm"] = job.algorithm;
  j["base_gains"] = job.base_gains_source;
  j["free"] = job.space.names;
  j["cost"] = r.optimizer.best_cost;
  j["base_cost"] = r.base_cost;
  j["evaluations"] = r.optimizer.evaluations;
  j["generations"] = r.optimizer.generations;
  j["stop_reason"] = stop_reason_name(r.optimizer.reason);
  j["scenarios"] = runs_json(job, r.best_runs);
  return j;
}

TuneResult run_tuning_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o) {
  namespace fs = std::filesystem;
  TuneResult res;
  res.out = o.out.empty() ? job.output : o.out;
  const fs::path& out = res.out;

  // Never overwrite a run silently; never resume a run of another job.
  std::error_code ec;
  if (!o.resume) {
    if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
      throw TuneError("output directory " + out.string() +
                      " already exists; continue it with --resume or choose another with --out");
    fs::create_directories(out, ec);
    if (ec) throw TuneError(out.string() + ": cannot create the output directory: " + ec.message());
    write_file_atomically(out / "job.toml", job_text);
  } else {
    if (!fs::exists(EvaluationLog::checkpoint_file(out)))
      throw TuneError(out.string() + ": no checkpoint to resume from (checkpoint.json missing)");
    if (read_text(out / "job.toml") != job_text)
      throw TuneError(out.string() + ": the job file differs from the one this run started with (" +
                      (out / "job.toml").string() + "); a resumed run must use the same job");
    if (fs::exists(out / "best.json"))
      throw TuneError(out.string() + ": this run has already finished (best.json exists)");
  }

  std::shared_ptr<spdlog::logger> log;
  if (o.log_to_file) {
    log = std::make_shared<spdlog::logger>(
        "tune", std::make_shared<spdlog::sinks::basic_file_sink_mt>((out / "tune.log").string()));
  } else {
    log = std::make_shared<spdlog::logger>("tune", std::make_shared<spdlog::sinks::null_sink_mt>());
  }
  log->flush_on(spdlog::level::info);

  EvaluationLog elog(out, o.resume);
  TuningObjective objective(job, o.threads);
  log->info("{} job '{}' ({}), controller {}, algorithm {}, seed {}, {} free gains, {} scenarios, {} threads",
            o.resume ? "resuming" : "starting", job.name, job.file.string(),
            controller_kind_name(job.controller), job.algorithm, job.seed, job.space.dim(),
            job.scenarios.size(), objective.threads());
  if (o.resume) log->info("replaying {} logged batches ({} evaluations)", elog.replay().size(), elog.evaluations());

  // history.csv is rebuilt from the replayed batches, then grows batch by batch.
  std::FILE* hist = std::fopen((out / "history.csv").c_str(), "w");
  if (!hist) throw TuneError((out / "history.csv").string() + ": cannot write");
  std::fprintf(hist, "batch,generation,evaluations,best,median,elapsed_s\n");

  const auto t0 = std::chrono::steady_clock::now();
  const double previous_elapsed = elog.replay().empty() ? 0.0 : elog.replay().back().elapsed_s;
  const long planned = planned_evaluations(job.algorithm, job.optimizer, job.budget);
  size_t replay_next = 0;
  long batch = 0, live_evals = 0;
  double live_time = 0.0, last_elapsed = 0.0;
  bool last_replayed = false;

  const BatchObjective batch_objective = [&](const std::vector<Eigen::VectorXd>& pts,
                                              std::vector<double>& costs) {
    const std::uint64_t h = hash_points(pts);
    double elapsed;
    bool replayed = false;
    if (replay_next < elog.replay().size()) {
      const LoggedBatch& b = elog.replay()[replay_next];
      if (b.points_hash != h || b.costs.size() != pts.size())
        throw TuneError(out.string() + ": the checkpoint does not match this run (batch " +
                        std::to_string(replay_next + 1) +
                        " asked for other points); was it made by another version?");
      costs = b.costs;
      elapsed = b.elapsed_s;
      ++replay_next;
      replayed = true;
    } else {
      const auto a = std::chrono::steady_clock::now();
      objective.evaluate(pts, costs);
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      live_time += dt;
      live_evals += static_cast<long>(pts.size());
      elapsed = previous_elapsed + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      elog.append({h, elapsed, costs});
    }
    last_elapsed = elapsed;
    last_replayed = replayed;
  };

  // The optimizer reports a record after each batch (NLopt: after each group of evaluations);
  // history, checkpoints and progress follow those records.
  RunHooks hooks;
  hooks.on_batch = [&](const BatchRecord& rec, const OptimizerResult&) {
    ++batch;
    std::fprintf(hist, "%ld,%ld,%ld,%.17g,%.17g,%.3f\n", batch, rec.generation, rec.evaluations,
                 rec.best, rec.median, last_elapsed);
    std::fflush(hist);
    if (!last_replayed && batch % job.checkpoint_every == 0)
      elog.checkpoint({{"job", job.name}, {"status", "running"}});
    if (o.on_progress) {
      TuneProgress p;
      p.batch = batch;
      p.generation = rec.generation;
      p.evaluations = rec.evaluations;
      p.planned_evaluations = planned;
      p.best = rec.best;
      p.elapsed_s = last_elapsed;
      p.replaying = last_replayed;
      p.evals_per_s = live_time > 0 ? live_evals / live_time : 0.0;
      if (planned > 0 && p.evals_per_s > 0) p.eta_s = (planned - rec.evaluations) / p.evals_per_s;
      else if (job.budget.wall_seconds > 0) p.eta_s = std::max(0.0, job.budget.wall_seconds - last_elapsed);
      o.on_progress(p);
    }
  };
  hooks.should_stop = [&] {
    // Replayed batches are never interrupted: they cost nothing and keep the log consistent.
    return replay_next >= elog.replay().size() && o.should_stop && o.should_stop();
  };

  OptimizerOptions oo = job.optimizer;
  oo.seed = job.seed;
  std::unique_ptr<Optimizer> opt = make_optimizer(job.algorithm, oo);
  // The base gains start the search (cuckoo search: nest 0; local methods: the start point),
  // clipped into the box when the job's bounds exclude them.
  const Eigen::VectorXd x0 = job.space.to_unit(
      [&] {
        Eigen::VectorXd v(job.space.dim());
        for (int i = 0; i < job.space.dim(); ++i) {
          const auto& names = job.base_gains.names;
          const auto it = std::find(names.begin(), names.end(), job.space.names[static_cast<size_t>(i)]);
          v[i] = job.base_gains.values[static_cast<Eigen::Index>(it - names.begin())];
        }
        return v;
      }()).cwiseMax(0.0).cwiseMin(1.0);
  res.optimizer = opt->minimize(batch_objective, job.space.dim(), x0, job.budget, hooks);
  std::fclose(hist);
  res.replayed_batches = static_cast<long>(replay_next);

  res.interrupted = res.optimizer.reason == StopReason::Interrupted;
  const bool failed = res.optimizer.reason == StopReason::Failed;
  elog.checkpoint({{"job", job.name},
                   {"status", res.interrupted ? "interrupted" : failed ? "failed" : "finished"}});

  nlohmann::json summary;
  summary["software"] = std::string("quadtune ") + QUADTUNE_VERSION;
  summary["job"] = job.name;
  summary["job_file"] = job.file.string();
  summary["controller"] = controller_kind_name(job.controller);
  summary["algorithm"] = opt->name();
  summary["seed"] = job.seed;
  summary["threads"] = objective.threads();
  summary["evaluations"] = res.optimizer.evaluations;
  summary["generations"] = res.optimizer.generations;
  summary["replayed_batches"] = res.replayed_batches;
  summary["stop_reason"] = stop_reason_name(res.optimizer.reason);
  summary["stop_sentence"] = stop_reason_sentence(res.optimizer, job.budget);
  summary["message"] = res.optimizer.message;
  summary["simulations_this_session"] = objective.simulations();
  summary["diverged_simulations_this_session"] = objective.diverged();
  summary["wall_s_this_session"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["evaluations_per_s"] = live_time > 0 ? live_evals / live_time : 0.0;

  if (failed || res.optimizer.best_unit.size() == 0) {
    summary["finished"] = false;
    write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
    log->error("run failed: {}", res.optimizer.message);
    throw TuneError("tuning failed: " + res.optimizer.message);
  }

  res.best_params = job.space.to_params(res.optimizer.best_unit);
  res.best_gains = job.gains_at(res.best_params);
  res.best_gains.name = job.name + " (tuned)";
  res.best_gains.source = "quadtune tune " + job.file.string() + ", seed " + std::to_string(job.seed);
  summary["best_cost"] = res.optimizer.best_cost;
  summary["best_gains"] = to_json(res.best_gains)["gains"];
  if (res.interrupted) {
    summary["finished"] = false;
    write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
    log->info("interrupted after {} evaluations; best so far {:.9g}; checkpoint written",
              res.optimizer.evaluations, res.optimizer.best_cost);
    return res;
  }

  res.best_runs = objective.summaries_of_params(res.best_params);
  res.base_cost = objective.cost_of_params(job.space.to_params(x0));
  summary["base_cost"] = res.base_cost;
  summary["finished"] = true;
  summary["scenarios"] = runs_json(job, res.best_runs);
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  write_file_atomically(out / "best.json", best_json(job, res).dump(2) + "\n");
  res.finished = true;
  log->info("finished: {} ({} evaluations), best cost {:.9g} (base {:.9g})",
            stop_reason_sentence(res.optimizer, job.budget), res.optimizer.evaluations,
            res.optimizer.best_cost, res.base_cost);
  return res;
}

}  // namespace quadtune
