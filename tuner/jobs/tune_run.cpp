#include "tuner/jobs/tune_run.hpp"

#include "core/px4/tasks.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "core/run_summary.hpp"
#include "core/version.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/evaluation/checkpoint_schedule.hpp"
#include "tuner/evaluation/lane_coverage.hpp"
#include "tuner/evaluation/logged_objective.hpp"
#include "tuner/evaluation/replay_objective.hpp"
#include "tuner/jobs/run_history.hpp"
#include "tuner/jobs/run_parts.hpp"
#include "tuner/jobs/warm_start.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune {

namespace {

/// One entry per case: the scenario it came from, its label (with the draw), its weight.
nlohmann::json runs_json(const JobSpec& job, const TuneResult& r) {
  nlohmann::json a = nlohmann::json::array();
  for (size_t i = 0; i < r.best_runs.size(); ++i) {
    const size_t s = i < r.case_scenarios.size() ? r.case_scenarios[i] : i;
    if (job.px4) {
      // A px4 case in the names docs/px4.md#metrics gives them.
      const px4::RunOptions& o = job.px4->scenarios[s].run;
      const RunSummary& m = r.best_runs[i];
      nlohmann::json j;
      j["task"] = px4::task_name(o.task);
      j["T"] = m.Ts;
      j["label"] = i < r.case_labels.size() ? r.case_labels[i] : job.scenarios[s].label;
      j["weight"] = job.scenarios[s].weight;
      j["status"] = m.diverged ? "diverged" : "completed";
      j["T_flown"] = m.t_end;
      j["L"] = m.terms.L;
      j["objective"] = m.objective;
      j["J_track"] = m.terms.tracking;
      j["P_wrench_rms"] = m.terms.mechanical;
      j["P_copper_mean"] = m.terms.electrical;
      j["pos_rms"] = m.rms_pos.x();
      j["peak_tilt"] = m.peak_tilt;
      j["peak_current"] = m.peak_current;
      j["alloc_saturated_frac"] =
          m.samples > 0 ? static_cast<double>(m.infeasible_samples) / static_cast<double>(m.samples) : 0.0;
      a.push_back(j);
      continue;
    }
    nlohmann::json j = scenario_to_json(job.scenarios[s].scenario);
    j["label"] = i < r.case_labels.size() ? r.case_labels[i] : job.scenarios[s].label;
    j["weight"] = job.scenarios[s].weight;
    j.update(summary_to_json(r.best_runs[i]));
    j.erase("wall_s");  // keep best.json a function of the job alone
    a.push_back(j);
  }
  return a;
}

/// What each constraint did: its value at the best gains against its limit, and how many
/// candidates or runs it penalised. A constraint "binds" when the best lies within 2 % of its
/// limit, or (Theorem 1) when it ruled candidates out.
nlohmann::json constraints_report(const JobSpec& job, const TuningObjective& objective,
                                  const std::vector<RunSummary>& best_runs,
                                  const Eigen::VectorXd& best_params,
                                  std::vector<std::string>& notes) {
  nlohmann::json j = nlohmann::json::object();
  const ConstraintOptions& c = job.constraints;
  char buf[256];
  if (c.theorem1) {
    const Candidate cand = objective.candidate_at(best_params);
    const double v = cand.controller
                         ? objective.theorem1_violation_of(std::get<PcController>(*cand.controller).gains())
                         : 1.0;
    const bool binds = objective.theorem1_rejected() > 0;
    j["theorem1"] = {{"met_at_best", v == 0.0},
                     {"violation_at_best", v},
                     {"rejected_candidates", objective.theorem1_rejected()},
                     {"binds", binds}};
    std::snprintf(buf, sizeof buf, "theorem1: %s at the best gains; ruled out %ld candidates%s",
                  v == 0.0 ? "met" : "NOT met", objective.theorem1_rejected(),
                  binds ? " (binds)" : "");
    notes.emplace_back(buf);
  }
  auto limit = [&](const char* key, const std::optional<double>& lim, auto measure) {
    if (!lim) return;
    double worst = 0.0;
    for (const RunSummary& r : best_runs) worst = std::max(worst, measure(r));
    const bool binds = worst >= 0.98 * *lim;
    j[key] = {{"limit", *lim}, {"worst_at_best", worst}, {"binds", binds},
              {"penalised_runs", objective.limit_penalised()}};
    std::snprintf(buf, sizeof buf, "%s: %.6g at the best gains (limit %.6g)%s", key, worst, *lim,
                  binds ? " (binds)" : "");
    notes.emplace_back(buf);
  };
  limit("max_infeasible_fraction", c.max_infeasible_fraction, [](const RunSummary& r) {
    return r.samples > 0 ? static_cast<double>(r.infeasible_samples) / static_cast<double>(r.samples) : 0.0;
  });
  limit("max_peak_current", c.max_peak_current, [](const RunSummary& r) { return r.peak_current; });
  limit("max_tilt", c.max_tilt, [](const RunSummary& r) { return r.peak_tilt; });
  return j;
}

/// The robust set-up of a job, for summary.json and best.json.
nlohmann::json robust_json(const JobSpec& job) {
  nlohmann::json j;
  j["aggregate"] = aggregate_kind_name(job.aggregate.kind);
  if (job.aggregate.kind == AggregateKind::CVaR) j["cvar_level"] = job.aggregate.alpha;
  if (job.aggregate.kind == AggregateKind::MeanPlusStd) j["kappa"] = job.aggregate.kappa;
  if (!job.uncertainty.empty()) {
    nlohmann::json u;
    u["samples"] = job.uncertainty.samples;
    u["seed"] = job.uncertainty.seed;
    u["sampling"] = "latin hypercube";
    for (const UncertainParameter& p : job.uncertainty.parameters)
      u["parameters"][p.target->key] = p.distribution.describe();
    j["uncertainty"] = u;
  }
  return j;
}

/// best.json's and summary.json's `validation`: the summary, {"error": why} when it could not
/// run, or null when the job asked for none.
nlohmann::json tune_validation_json(const TuneResult& r) {
  if (r.validation) return to_json(*r.validation);
  if (r.validation_error) return {{"error", *r.validation_error}};
  return nullptr;
}

}  // namespace

nlohmann::json best_json(const JobSpec& job, const TuneResult& r) {
  nlohmann::json j = to_json(r.best_gains);
  j["software"] = std::string("quadtune ") + version();
  j["job"] = job.name;
  j["job_file"] = job.file.string();
  j["seed"] = job.seed;
  j["algorithm"] = job.algorithm;
  j["base_gains"] = job.base_gains_source;
  j["free"] = job.space.names;
  // The free gains' base values: what a rollback restores (export's px4-params rollback file).
  nlohmann::json base = nlohmann::json::object();
  for (const std::string& name : job.space.names)
    for (std::size_t i = 0; i < job.base_gains.names.size(); ++i)
      if (job.base_gains.names[i] == name) base[name] = job.base_gains.values[static_cast<Eigen::Index>(i)];
  j["base_values"] = base;
  j["cost"] = r.optimizer.best_cost;
  j["base_cost"] = r.base_cost;
  j["evaluations"] = r.optimizer.evaluations;
  j["generations"] = r.optimizer.generations;
  j["stop_reason"] = stop_reason_name(r.optimizer.reason);
  j["scenarios"] = runs_json(job, r);
  // Only robust jobs carry these, so a nominal job's best.json reads as it always has.
  if (!job.uncertainty.empty() || job.aggregate.kind != AggregateKind::Mean) j["robust"] = robust_json(job);
  if (r.validation || r.validation_error) j["validation"] = tune_validation_json(r);
  return j;
}

TuneResult run_tuning_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o) {
  TuneResult res;
  res.out = o.out.empty() ? job.output : o.out;
  // Read before the folder is made: a refused warm start writes nothing.
  const std::optional<WarmStart> warm = load_warm_start(job);
  const RunDirectory dir = o.resume ? RunDirectory::resume(res.out, job_text)
                                    : RunDirectory::start(res.out, job_text);
  const auto log = make_run_log(dir, o.log_to_file);

  EvaluationLog elog(dir.path(), o.resume);
  if (o.backend) o.backend->begin_job(job, job_text);
  if (o.validation_executor) o.validation_executor->begin_job(job, job_text);
  TuningObjective objective = o.backend ? TuningObjective(job, std::make_unique<LentBackend>(*o.backend))
                                         : TuningObjective(job, o.threads);
  log->info("{} job '{}' ({}), controller {}, algorithm {}, seed {}, {} free gains, {} scenarios, {} threads",
            o.resume ? "resuming" : "starting", job.name, job.file.string(),
            controller_kind_name(job.controller), job.algorithm, job.seed, job.space.dim(),
            job.scenarios.size(), objective.threads());
  if (o.resume) log->info("replaying {} logged batches ({} evaluations)", elog.replay().size(), elog.evaluations());
  // Said once, where a user looks first: tune.log, and the progress before its first line.
  std::vector<std::string> outside = outside_lanes(objective.case_set(), job);
  for (const std::string& line : outside) log->info("{}", line);

  // Decorators on the objective: live batches are timed and logged; a resumed run's logged
  // batches are answered from the log first.
  const double previous_elapsed = elog.replay().empty() ? 0.0 : elog.replay().back().elapsed_s;
  LoggedObjective logged(
      elog, [&](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) { objective.evaluate(p, c); },
      previous_elapsed);
  ReplayObjective replay(elog.replay(), logged, dir.path());

  // history.csv is rebuilt from the replayed batches, then grows batch by batch.
  HistoryWriter history(dir.history_file());
  const long planned = planned_evaluations(job.algorithm, job.optimizer, job.budget);
  long batch = 0;
  CheckpointSchedule checkpoints(job.checkpoint_seconds, job.checkpoint_every);

  // The optimizer reports a record after each batch (NLopt: after each group of evaluations);
  // history, checkpoints and progress follow those records.
  RunHooks hooks;
  hooks.on_batch = [&](const BatchRecord& rec, const OptimizerResult&) {
    ++batch;
    history.append({batch, rec.generation, rec.evaluations, rec.best, rec.median, replay.last_elapsed()});
    if (!replay.last_replayed() && checkpoints.due())
      elog.checkpoint({{"job", job.name}, {"status", "running"}});
    if (o.on_progress) {
      TuneProgress p = progress_after(batch, rec.generation, rec.evaluations, planned, replay, logged, job.budget);
      p.best = rec.best;
      if (batch == 1) p.outside_lanes = std::move(outside);
      o.on_progress(p);
    }
  };
  hooks.should_stop = [&] {
    // Replayed batches are never interrupted: they cost nothing and keep the log consistent.
    return !replay.replaying() && o.should_stop && o.should_stop();
  };

  OptimizerOptions oo = optimizer_options_for(job, objective.case_set().size());
  std::unique_ptr<Optimizer> opt = make_optimizer(job.algorithm, oo);
  const Eigen::VectorXd x0 = start_point(job);
  if (warm) log->info("warm start from {}: its best point", warm->dir.string());
  res.optimizer = opt->minimize(replay.objective(), job.space.dim(), warm ? warm->points.front() : x0, job.budget, hooks);
  res.replayed_batches = replay.replayed_batches();

  res.interrupted = res.optimizer.reason == StopReason::Interrupted;
  const bool failed = res.optimizer.reason == StopReason::Failed;
  elog.checkpoint({{"job", job.name},
                   {"status", res.interrupted ? "interrupted" : failed ? "failed" : "finished"}});

  nlohmann::json summary = summary_head(job, opt->name(), objective.threads());
  add_run_counts(summary, res.optimizer, res.replayed_batches, job.budget);
  add_session_counts(summary, objective, logged);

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
  for (size_t c = 0; c < objective.case_set().size(); ++c) {
    res.case_labels.push_back(objective.case_set().labels()[c]);
    res.case_scenarios.push_back(objective.case_set().scenario_of(c));
  }
  res.base_cost = objective.cost_of_params(job.space.to_params(x0));
  summary["base_cost"] = res.base_cost;
  summary["finished"] = true;
  summary["scenarios"] = runs_json(job, res);
  summary["robust"] = robust_json(job);
  summary["cases"] = objective.cases().size();
  summary["constraints"] = constraints_report(job, objective, res.best_runs, res.best_params,
                                              res.constraint_notes);
  for (const std::string& n : res.constraint_notes) log->info("constraint {}", n);
  // The held-out check of the best gains (docs/jobs.md#validation), before best.json so
  // that best.json carries its summary.
  if (job.validation.runs > 0) {
    ValidationRunOptions vo;
    vo.threads = o.threads;
    vo.gains_file = dir.best_file().string();
    vo.on_progress = o.on_validation_progress;
    vo.executor = o.validation_executor;
    try {
      // Beside the base gains on the same draws: a tuned set is only as good as its start.
      const ValidationComparison v = validate_against_base(job, res.best_gains, vo, "the tuned gains");
      write_validation(dir.path(), v);
      res.validation = validation_summary(v);
      log->info("validation: {} of {} held-out runs failed (upper bound {:.4g} at 95 %), seed {}",
                v.gains.failures.size(), v.gains.runs, v.gains.bound.upper, v.gains.seed);
      const ValidationVerdict& verdict = res.validation->verdict;
      log->info("validation: {}", verdict.headline());
      for (const std::string& w : verdict.warnings()) log->warn("{}", w);
    } catch (const std::exception& e) {
      res.validation.reset();
      res.validation_error = e.what();
      log->error("validation failed: {}", e.what());
    }
    summary["validation"] = tune_validation_json(res);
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
