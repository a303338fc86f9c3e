#include "tuner/tune_run.hpp"

#include <algorithm>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include "core/run_summary.hpp"
#include "tuner/checkpoint.hpp"
#include "tuner/logged_objective.hpp"
#include "tuner/replay_objective.hpp"
#include "tuner/run_history.hpp"
#include "tuner/optimizer_factory.hpp"
#include "tuner/tuning_objective.hpp"
#include "tuner/validation.hpp"

namespace quadtune {

namespace {

long planned_evaluations(const JobSpec& job) {
  long plan = job.budget.max_evaluations;
  if (job.algorithm == "csa" && job.budget.max_generations > 0) {
    const long by_gen = job.cuckoo.nests * (1 + 2 * job.budget.max_generations);
    plan = plan > 0 ? std::min(plan, by_gen) : by_gen;
  }
  return plan;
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
  if (!r.validation.is_null()) j["validation"] = r.validation;
  return j;
}

namespace {

/// The base gains start the search (cuckoo search: nest 0; local methods: the start point),
/// clipped into the box when the job's bounds exclude them.
Eigen::VectorXd start_point(const JobSpec& job) {
  Eigen::VectorXd v(job.space.dim());
  const auto& names = job.base_gains.names;
  for (int i = 0; i < job.space.dim(); ++i) {
    const auto it = std::find(names.begin(), names.end(), job.space.names[static_cast<size_t>(i)]);
    v[i] = job.base_gains.values[static_cast<Eigen::Index>(it - names.begin())];
  }
  return job.space.to_unit(v).cwiseMax(0.0).cwiseMin(1.0);
}

std::shared_ptr<spdlog::logger> make_log(const RunDirectory& dir, bool to_file) {
  std::shared_ptr<spdlog::logger> log;
  if (to_file) {
    log = std::make_shared<spdlog::logger>(
        "tune", std::make_shared<spdlog::sinks::basic_file_sink_mt>(dir.log_file().string()));
  } else {
    log = std::make_shared<spdlog::logger>("tune", std::make_shared<spdlog::sinks::null_sink_mt>());
  }
  log->flush_on(spdlog::level::info);
  return log;
}

}  // namespace

TuneResult run_tuning_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o) {
  TuneResult res;
  res.out = o.out.empty() ? job.output : o.out;
  const RunDirectory dir = o.resume ? RunDirectory::resume(res.out, job_text)
                                    : RunDirectory::start(res.out, job_text);
  const auto log = make_log(dir, o.log_to_file);

  EvaluationLog elog(dir.path(), o.resume);
  TuningObjective objective(job, o.threads);
  log->info("{} job '{}' ({}), controller {}, algorithm {}, seed {}, {} free gains, {} scenarios, {} threads",
            o.resume ? "resuming" : "starting", job.name, job.file.string(),
            controller_kind_name(job.controller), job.algorithm, job.seed, job.space.dim(),
            job.scenarios.size(), objective.threads());
  if (o.resume) log->info("replaying {} logged batches ({} evaluations)", elog.replay().size(), elog.evaluations());

  // Decorators on the objective: live batches are timed and logged; a resumed run's logged
  // batches are answered from the log first.
  const double previous_elapsed = elog.replay().empty() ? 0.0 : elog.replay().back().elapsed_s;
  LoggedObjective logged(
      elog, [&](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) { objective.evaluate(p, c); },
      previous_elapsed);
  ReplayObjective replay(elog.replay(), logged, dir.path());

  // history.csv is rebuilt from the replayed batches, then grows batch by batch.
  HistoryWriter history(dir.history_file());
  const long planned = planned_evaluations(job);
  long batch = 0;

  // The optimizer reports a record after each batch (NLopt: after each group of evaluations);
  // history, checkpoints and progress follow those records.
  RunHooks hooks;
  hooks.on_batch = [&](const BatchRecord& rec, const OptimizerResult&) {
    ++batch;
    history.append({batch, rec.generation, rec.evaluations, rec.best, rec.median, replay.last_elapsed()});
    if (!replay.last_replayed() && batch % job.checkpoint_every == 0)
      elog.checkpoint({{"job", job.name}, {"status", "running"}});
    if (o.on_progress) {
      TuneProgress p;
      p.batch = batch;
      p.generation = rec.generation;
      p.evaluations = rec.evaluations;
      p.planned_evaluations = planned;
      p.best = rec.best;
      p.elapsed_s = replay.last_elapsed();
      p.replaying = replay.last_replayed();
      p.evals_per_s = logged.rate();
      if (planned > 0 && p.evals_per_s > 0) p.eta_s = (planned - rec.evaluations) / p.evals_per_s;
      else if (job.budget.wall_seconds > 0) p.eta_s = std::max(0.0, job.budget.wall_seconds - p.elapsed_s);
      o.on_progress(p);
    }
  };
  hooks.should_stop = [&] {
    // Replayed batches are never interrupted: they cost nothing and keep the log consistent.
    return !replay.replaying() && o.should_stop && o.should_stop();
  };

  OptimizerOptions oo;
  oo.seed = job.seed;
  oo.cuckoo = job.cuckoo;
  oo.nlopt = job.nlopt;
  std::unique_ptr<Optimizer> opt = make_optimizer(job.algorithm, oo);
  const Eigen::VectorXd x0 = start_point(job);
  res.optimizer = opt->minimize(replay.objective(), job.space.dim(), x0, job.budget, hooks);
  res.replayed_batches = replay.replayed_batches();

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
  summary["failed_simulations_this_session"] = objective.failed();
  summary["wall_s_this_session"] = logged.session_seconds();
  summary["evaluations_per_s"] = logged.rate();

  if (failed || res.optimizer.best_unit.size() == 0) {
    summary["finished"] = false;
    dir.write_summary(summary);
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
    dir.write_summary(summary);
    log->info("interrupted after {} evaluations; best so far {:.9g}; checkpoint written",
              res.optimizer.evaluations, res.optimizer.best_cost);
    return res;
  }

  res.best_runs = objective.summaries_of_params(res.best_params);
  res.base_cost = objective.cost_of_params(job.space.to_params(x0));
  summary["base_cost"] = res.base_cost;
  summary["finished"] = true;
  summary["scenarios"] = runs_json(job, res.best_runs);
  // The held-out check of the best gains (docs/jobs.md#validation), before best.json so
  // that best.json carries its summary.
  if (job.validation.runs > 0) {
    ValidationRunOptions vo;
    vo.threads = o.threads;
    vo.gains_file = dir.best_file().string();
    try {
      const ValidationResult v = validate_gains(job, res.best_gains, vo);
      write_validation(dir.path(), v);
      res.validation = validation_summary_json(v);
      log->info("validation: {} of {} held-out runs failed (upper bound {:.4g} at 95 %), seed {}",
                v.failures.size(), v.runs, v.bound.upper, v.seed);
    } catch (const std::exception& e) {
      res.validation = {{"error", e.what()}};
      log->error("validation failed: {}", e.what());
    }
    summary["validation"] = res.validation;
  }
  dir.write_summary(summary);
  dir.write_best(best_json(job, res));
  res.finished = true;
  log->info("finished: {} ({} evaluations), best cost {:.9g} (base {:.9g})",
            stop_reason_sentence(res.optimizer, job.budget), res.optimizer.evaluations,
            res.optimizer.best_cost, res.base_cost);
  return res;
}

}  // namespace quadtune
