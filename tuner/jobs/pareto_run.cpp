#include "tuner/jobs/pareto_run.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/version.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/evaluation/checkpoint_schedule.hpp"
#include "tuner/evaluation/lane_coverage.hpp"
#include "tuner/evaluation/logged_objective.hpp"
#include "tuner/evaluation/replay_objective.hpp"
#include "tuner/jobs/run_parts.hpp"
#include "tuner/jobs/warm_start.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/pareto/front_plot.hpp"
#include "tuner/pareto/knee.hpp"
#include "tuner/pareto/pareto_history.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune {

namespace {

std::vector<std::string> objective_names(const std::vector<ObjectiveTerm>& terms) {
  std::vector<std::string> n;
  for (ObjectiveTerm t : terms) n.push_back(objective_term_name(t));
  return n;
}

std::string axis_label(ObjectiveTerm t, ElectricalTerm electrical) {
  std::string s = objective_term_name(t);
  if (t == ObjectiveTerm::Electrical && electrical == ElectricalTerm::AboveHover) s += " above hover";
  const std::string unit = objective_term_unit(t);
  return unit.empty() ? s : s + " [" + unit + "]";
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

nlohmann::json score_json(const std::vector<std::string>& names, const PointScore& s) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = s.objectives[k];
  return j;
}

void write_text(const std::filesystem::path& file, const std::string& text) { write_file_atomically(file, text); }

/// front.csv: one row per point, the free gains and the objectives in the job's order.
std::string front_csv(const JobSpec& job, const ParetoTuneResult& r) {
  const std::vector<std::string> names = objective_names(r.objectives);
  std::string s = "point";
  for (const std::string& g : job.space.names) s += "," + g;
  for (const std::string& n : names) s += "," + n;
  s += ",violation,feasible,max_infeasible_fraction,peak_current,peak_tilt,evaluation,knee\n";
  for (std::size_t i = 0; i < r.front.size(); ++i) {
    const FrontEntry& e = r.front[i];
    s += std::to_string(i);
    for (Eigen::Index k = 0; k < e.free.size(); ++k) s += "," + number(e.free[k]);
    for (double f : e.score.objectives) s += "," + number(f);
    s += "," + number(e.score.violation) + "," + (e.score.feasible() ? "1" : "0");
    s += "," + number(e.extremes.infeasible_fraction) + "," + number(e.extremes.peak_current) + "," +
         number(e.extremes.peak_tilt);
    s += "," + std::to_string(e.evaluation) + "," + (r.knee && *r.knee == i ? "1" : "0") + "\n";
  }
  return s;
}

nlohmann::json front_json(const JobSpec& job, const ParetoTuneResult& r) {
  const std::vector<std::string> names = objective_names(r.objectives);
  nlohmann::json j;
  j["schema"] = "quadtune-front/1";
  j["software"] = std::string("quadtune ") + version();
  j["job"] = job.name;
  j["controller"] = controller_kind_name(job.controller);
  j["algorithm"] = job.algorithm;
  j["seed"] = job.seed;
  j["objectives"] = names;
  j["aggregate"] = aggregate_kind_name(job.aggregate.kind);
  j["electrical"] = job.scenarios.front().scenario.cost.electrical == ElectricalTerm::AboveHover ? "above_hover"
                                                                                                 : "absolute";
  j["reference"] = r.optimizer.reference;
  j["evaluations"] = r.optimizer.evaluations;
  j["generations"] = r.optimizer.generations;
  j["knee"] = r.knee ? nlohmann::json(*r.knee) : nlohmann::json(nullptr);
  j["knee_rule"] = "the smallest sum of objectives normalised by the front's ideal and nadir (docs/pareto.md#the-knee)";
  j["base"] = {{"objectives", score_json(names, r.base_score)},
               {"violation", r.base_score.violation},
               {"feasible", r.base_score.feasible()}};
  nlohmann::json pts = nlohmann::json::array();
  for (const FrontEntry& e : r.front) {
    nlohmann::json p;
    p["objectives"] = score_json(names, e.score);
    p["violation"] = e.score.violation;
    p["feasible"] = e.score.feasible();
    p["evaluation"] = e.evaluation;
    p["max_infeasible_fraction"] = e.extremes.infeasible_fraction;
    p["peak_current"] = e.extremes.peak_current;
    p["peak_tilt"] = e.extremes.peak_tilt;
    p["gains"] = to_json(e.gains);
    pts.push_back(std::move(p));
  }
  j["points"] = std::move(pts);
  return j;
}

}  // namespace

ParetoTuneResult run_pareto_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o) {
  if (job.aggregate.mode != ObjectiveMode::Pareto) throw std::invalid_argument("run_pareto_job: not a Pareto job");
  ParetoTuneResult res;
  res.objectives = job.aggregate.objectives;
  const std::vector<std::string> names = objective_names(res.objectives);
  const std::size_t m = res.objectives.size(), stride = pareto_log_stride(m);
  res.out = o.out.empty() ? job.output : o.out;
  const std::optional<WarmStart> warm = load_warm_start(job);  // before anything is written
  const RunDirectory dir = o.resume ? RunDirectory::resume(res.out, job_text) : RunDirectory::start(res.out, job_text);
  const auto log = make_run_log(dir, o.log_to_file);

  EvaluationLog elog(dir.path(), o.resume, stride);
  if (o.backend) o.backend->begin_job(job, job_text);
  if (o.validation_executor) o.validation_executor->begin_job(job, job_text);
  TuningObjective objective = o.backend ? TuningObjective(job, std::make_unique<LentBackend>(*o.backend))
                                         : TuningObjective(job, o.threads);
  log->info("{} Pareto job '{}' ({}), controller {}, algorithm {}, seed {}, {} free gains, {} scenarios, "
            "objectives {}, {} threads",
            o.resume ? "resuming" : "starting", job.name, job.file.string(), controller_kind_name(job.controller),
            job.algorithm, job.seed, job.space.dim(), job.scenarios.size(), nlohmann::json(names).dump(),
            objective.threads());
  if (o.resume) log->info("replaying {} logged batches ({} evaluations)", elog.replay().size(), elog.evaluations());
  std::vector<std::string> outside = outside_lanes(objective.case_set(), job);
  for (const std::string& line : outside) log->info("{}", line);

  // The log holds, per point, the objectives, the violation and the run extremes: a replayed
  // batch answers all of them, so front.csv's columns survive a resume.
  std::vector<PointScore> scores;
  std::vector<RunExtremes> extremes;
  const double previous_elapsed = elog.replay().empty() ? 0.0 : elog.replay().back().elapsed_s;
  LoggedObjective logged(
      elog,
      [&](const std::vector<Eigen::VectorXd>& p, std::vector<double>& flat) {
        objective.evaluate_scores(p, scores, &extremes);
        flat.clear();
        for (std::size_t i = 0; i < p.size(); ++i) {
          flat.insert(flat.end(), scores[i].objectives.begin(), scores[i].objectives.end());
          flat.push_back(scores[i].violation);
          flat.push_back(extremes[i].infeasible_fraction);
          flat.push_back(extremes[i].peak_current);
          flat.push_back(extremes[i].peak_tilt);
        }
      },
      previous_elapsed);
  ReplayObjective replay(elog.replay(), logged, dir.path(), stride);
  std::vector<RunExtremes> extremes_by_evaluation;
  const ScoreObjective score_objective = [&](const std::vector<Eigen::VectorXd>& p, std::vector<PointScore>& out) {
    std::vector<double> flat;
    replay(p, flat);
    out.assign(p.size(), PointScore{});
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double* v = flat.data() + i * stride;
      out[i].objectives.assign(v, v + m);
      out[i].violation = v[m];
      extremes_by_evaluation.push_back({v[m + 1], v[m + 2], v[m + 3]});
    }
  };

  ParetoHistoryWriter history(dir.history_file(), names);
  const long planned = planned_evaluations(job.algorithm, job.optimizer, job.budget);
  long batch = 0;
  CheckpointSchedule checkpoints(job.checkpoint_seconds, job.checkpoint_every);
  ParetoHooks hooks;
  hooks.on_generation = [&](const ParetoRecord& rec, const ParetoResult& so_far) {
    ++batch;
    ParetoRecord row = rec;
    row.elapsed_s = replay.last_elapsed();
    history.append(row, so_far.reference);
    if (!replay.last_replayed() && checkpoints.due())
      elog.checkpoint({{"job", job.name}, {"status", "running"}});
    if (o.on_progress) {
      TuneProgress p = progress_after(batch, rec.generation, rec.evaluations, planned, replay, logged, job.budget);
      p.hypervolume = rec.hypervolume;
      p.front_size = rec.front_size;
      if (batch == 1) p.outside_lanes = std::move(outside);
      o.on_progress(p);
    }
  };
  hooks.should_stop = [&] { return !replay.replaying() && o.should_stop && o.should_stop(); };

  OptimizerOptions oo = job.optimizer;
  oo.seed = job.seed;
  if (warm) {
    // The previous run's points join the initial population after the base gains.
    oo.nsga2.seeds = warm->points;
    log->info("warm start from {}: {} points in the initial population", warm->dir.string(), warm->points.size());
  }
  std::unique_ptr<ParetoOptimizer> opt = make_pareto_optimizer(job.algorithm, oo);
  const Eigen::VectorXd x0 = start_point(job);
  res.optimizer = opt->minimize(score_objective, job.space.dim(), static_cast<int>(m), x0, std::nullopt,
                                job.budget, hooks);
  res.replayed_batches = replay.replayed_batches();
  res.interrupted = res.optimizer.reason == StopReason::Interrupted;
  const bool failed = res.optimizer.reason == StopReason::Failed;
  elog.checkpoint({{"job", job.name}, {"status", res.interrupted ? "interrupted" : failed ? "failed" : "finished"}});

  nlohmann::json summary = summary_head(job, opt->name(), objective.threads());
  summary["mode"] = "pareto";
  summary["objectives"] = names;
  add_run_counts(summary, res.optimizer, res.replayed_batches, job.budget);
  summary["reference"] = res.optimizer.reference;
  summary["hypervolume"] = res.optimizer.history.empty() ? 0.0 : res.optimizer.history.back().hypervolume;
  add_session_counts(summary, objective, logged);

  if (failed || (res.optimizer.front.empty() && !res.optimizer.least_infeasible)) {
    summary["finished"] = false;
    dir.write_summary(summary);
    log->error("run failed: {}", res.optimizer.message);
    throw TuneError("tuning failed: " + res.optimizer.message);
  }
  auto entry_of = [&](const FrontPoint& fp) {
    FrontEntry e;
    e.free = job.space.to_params(fp.unit);
    e.gains = job.gains_at(e.free);
    e.score = fp.score;
    e.evaluation = fp.evaluation;
    if (fp.evaluation >= 1 && static_cast<std::size_t>(fp.evaluation) <= extremes_by_evaluation.size())
      e.extremes = extremes_by_evaluation[static_cast<std::size_t>(fp.evaluation - 1)];
    return e;
  };
  for (const FrontPoint& fp : res.optimizer.front) res.front.push_back(entry_of(fp));
  if (res.front.empty()) res.front.push_back(entry_of(*res.optimizer.least_infeasible));
  for (std::size_t i = 0; i < res.front.size(); ++i) res.front[i].gains.name = job.name + " (front point " + std::to_string(i) + ")";
  if (!res.optimizer.front.empty()) {
    std::vector<std::vector<double>> f;
    for (const FrontEntry& e : res.front) f.push_back(e.score.objectives);
    res.knee = knee_point(f);
  }
  {
    std::vector<PointScore> base;
    objective.evaluate_scores({x0}, base);
    res.base_score = base.front();
  }
  summary["front_size"] = res.optimizer.front.size();
  summary["knee"] = res.knee ? nlohmann::json(*res.knee) : nlohmann::json(nullptr);
  if (res.interrupted) {
    summary["finished"] = false;
    dir.write_summary(summary);
    log->info("interrupted after {} evaluations; front of {} points; checkpoint written", res.optimizer.evaluations,
              res.optimizer.front.size());
    return res;
  }

  // best.json is the knee's gain set (or, when nothing was feasible, the least infeasible
  // point's), in the single-objective run's form, so simulate --gains and export take it.
  const FrontEntry& chosen = res.front[res.knee.value_or(0)];
  TuneResult tr;
  tr.optimizer.best_unit = job.space.to_unit(chosen.free);
  tr.optimizer.best_cost = res.knee_cost = objective.cost_of_params(chosen.free);
  tr.optimizer.evaluations = res.optimizer.evaluations;
  tr.optimizer.generations = res.optimizer.generations;
  tr.optimizer.reason = res.optimizer.reason;
  tr.best_params = chosen.free;
  tr.best_gains = chosen.gains;
  tr.best_gains.name = job.name + (res.knee ? " (knee of the front)" : " (least infeasible point)");
  tr.best_gains.source = "quadtune tune " + job.file.string() + ", seed " + std::to_string(job.seed) +
                         (res.knee ? ", front point " + std::to_string(*res.knee) : std::string());
  tr.best_runs = objective.summaries_of_params(chosen.free);
  for (size_t c = 0; c < objective.case_set().size(); ++c) {
    tr.case_labels.push_back(objective.case_set().labels()[c]);
    tr.case_scenarios.push_back(objective.case_set().scenario_of(c));
  }
  tr.base_cost = objective.cost_of_params(job.space.to_params(x0));

  write_text(dir.path() / "front.csv", front_csv(job, res));
  write_text(dir.path() / "front.json", front_json(job, res).dump(2) + "\n");
  FrontPlot plot;
  plot.title = job.name + ": " + std::to_string(res.optimizer.front.size()) + " non-dominated gain sets";
  const ElectricalTerm electrical = job.scenarios.front().scenario.cost.electrical;
  for (ObjectiveTerm t : res.objectives) plot.axes.push_back(axis_label(t, electrical));
  if (res.knee)
    for (const FrontEntry& e : res.front) plot.front.push_back(e.score.objectives);
  if (res.base_score.feasible()) plot.base = res.base_score.objectives;
  plot.knee = res.knee;
  write_text(dir.path() / "front.svg", front_svg(plot));

  if (job.validation.runs > 0) {
    ValidationRunOptions vo;
    vo.threads = o.threads;
    vo.gains_file = dir.best_file().string();
    vo.on_progress = o.on_validation_progress;
    vo.executor = o.validation_executor;
    try {
      const ValidationComparison v = validate_against_base(job, tr.best_gains, vo, "the knee's gains");
      write_validation(dir.path(), v);
      tr.validation = res.validation = validation_summary(v);
      log->info("validation of the knee: {} of {} held-out runs failed (upper bound {:.4g} at 95 %), seed {}",
                v.gains.failures.size(), v.gains.runs, v.gains.bound.upper, v.gains.seed);
      log->info("validation: {}", res.validation->verdict.headline());
    } catch (const std::exception& e) {
      tr.validation_error = res.validation_error = e.what();
      log->error("validation failed: {}", e.what());
    }
  }
  nlohmann::json best = best_json(job, tr);
  best["pareto"] = {{"objectives", names},
                    {"point", res.knee ? nlohmann::json(*res.knee) : nlohmann::json(nullptr)},
                    {"knee", res.knee.has_value()},
                    {"feasible", chosen.score.feasible()},
                    {"scores", score_json(names, chosen.score)},
                    {"front_size", res.optimizer.front.size()},
                    {"front", "front.json"}};
  summary["finished"] = true;
  summary["base_objectives"] = score_json(names, res.base_score);
  summary["base_feasible"] = res.base_score.feasible();
  if (res.validation) summary["validation"] = to_json(*res.validation);
  else if (res.validation_error) summary["validation"] = {{"error", *res.validation_error}};
  dir.write_summary(summary);
  dir.write_best(best);
  res.finished = true;
  log->info("finished: {} ({} evaluations), front of {} points, hypervolume {:.9g}, knee {}",
            stop_reason_sentence(res.optimizer, job.budget), res.optimizer.evaluations, res.optimizer.front.size(),
            summary["hypervolume"].get<double>(), res.knee ? std::to_string(*res.knee) : "none");
  return res;
}

TuneResult run_any_job(const JobSpec& job, const std::string& job_text, const TuneOptions& o) {
  if (job.aggregate.mode != ObjectiveMode::Pareto) return run_tuning_job(job, job_text, o);
  const ParetoTuneResult p = run_pareto_job(job, job_text, o);
  TuneResult r;
  r.out = p.out;
  r.optimizer.evaluations = p.optimizer.evaluations;
  r.optimizer.generations = p.optimizer.generations;
  r.optimizer.reason = p.optimizer.reason;
  r.optimizer.message = p.optimizer.message;
  r.optimizer.best_cost = p.knee_cost;
  r.interrupted = p.interrupted;
  r.finished = p.finished;
  r.replayed_batches = p.replayed_batches;
  r.validation = p.validation;
  r.validation_error = p.validation_error;
  if (!p.front.empty()) {
    const FrontEntry& e = p.front[p.knee.value_or(0)];
    r.best_gains = e.gains;
    r.best_params = e.free;
  }
  return r;
}

nlohmann::json read_front_json(const std::filesystem::path& run_dir) {
  const std::filesystem::path file = run_dir / "front.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": missing; is " + run_dir.string() + " a finished Pareto run?");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object() || j.value("schema", "") != "quadtune-front/1" || !j.contains("points") ||
      !j["points"].is_array())
    throw std::runtime_error(file.string() + ": not a quadtune front (expected schema quadtune-front/1 with points)");
  return j;
}

GainSet front_point_gains(const std::filesystem::path& run_dir, const std::string& point) {
  const nlohmann::json j = read_front_json(run_dir);
  const std::size_t n = j["points"].size();
  std::size_t k = 0;
  if (point == "knee") {
    if (!j["knee"].is_number_unsigned())
      throw std::runtime_error(run_dir.string() + ": the front has no knee (no point was feasible); "
                               "choose --point 0");
    k = j["knee"].get<std::size_t>();
  } else {
    std::size_t used = 0;
    unsigned long v = 0;
    try {
      v = std::stoul(point, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != point.size() || point.empty() || point[0] == '-')
      throw std::runtime_error("--point " + point + ": expected \"knee\" or a point index 0.." + std::to_string(n - 1) +
                               " (front.csv's first column)");
    k = v;
  }
  if (k >= n)
    throw std::runtime_error("--point " + point + ": the front has " + std::to_string(n) + " points (0.." +
                             std::to_string(n - 1) + ")");
  return parse_gain_set(j["points"][k]["gains"], (run_dir / "front.json").string() + ": points[" + std::to_string(k) + "]");
}

}  // namespace quadtune
