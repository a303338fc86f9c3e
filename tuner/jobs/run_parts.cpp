#include "tuner/jobs/run_parts.hpp"

#include <algorithm>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/null_sink.h>

#include "core/controllers/controller_kind.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/version.hpp"

namespace quadtune {

Eigen::VectorXd start_point(const JobSpec& job) {
  Eigen::VectorXd v(job.space.dim());
  const auto& names = job.base_gains.names;
  for (int i = 0; i < job.space.dim(); ++i) {
    const auto it = std::find(names.begin(), names.end(), job.space.names[static_cast<size_t>(i)]);
    v[i] = job.base_gains.values[static_cast<Eigen::Index>(it - names.begin())];
  }
  return job.space.to_unit(v).cwiseMax(0.0).cwiseMin(1.0);
}

std::shared_ptr<spdlog::logger> make_run_log(const RunDirectory& dir, bool to_file) {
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

TuneProgress progress_after(long batch, long generation, long evaluations, long planned,
                            const ReplayObjective& replay, const LoggedObjective& logged, const StopCriteria& budget) {
  TuneProgress p;
  p.batch = batch;
  p.generation = generation;
  p.evaluations = evaluations;
  p.planned_evaluations = planned;
  p.elapsed_s = replay.last_elapsed();
  p.replaying = replay.last_replayed();
  p.evals_per_s = logged.rate();
  if (planned > 0 && p.evals_per_s > 0) p.eta_s = (planned - evaluations) / p.evals_per_s;
  else if (budget.wall_seconds > 0) p.eta_s = std::max(0.0, budget.wall_seconds - p.elapsed_s);
  return p;
}

static_assert(kAutoFullLaneCases == static_cast<std::size_t>(kLaneWidth),
              "auto's rule counts the cases that fill one batch of SIMD lanes");

OptimizerOptions optimizer_options_for(const JobSpec& job, std::size_t cases_per_evaluation) {
  OptimizerOptions o = job.optimizer;
  o.seed = job.seed;
  o.portfolio = resolve_auto_batch(o.portfolio, cases_per_evaluation);
  return o;
}

nlohmann::json summary_head(const JobSpec& job, const std::string& algorithm, int threads) {
  nlohmann::json s;
  s["software"] = std::string("quadtune ") + version();
  s["job"] = job.name;
  s["job_file"] = job.file.string();
  s["controller"] = controller_kind_name(job.controller);
  s["algorithm"] = algorithm;
  s["seed"] = job.seed;
  s["threads"] = threads;
  return s;
}

void add_session_counts(nlohmann::json& summary, const TuningObjective& objective, const LoggedObjective& logged) {
  summary["simulations_this_session"] = objective.simulations();
  summary["diverged_simulations_this_session"] = objective.diverged();
  summary["failed_simulations_this_session"] = objective.failed();
  summary["wall_s_this_session"] = logged.session_seconds();
  summary["evaluations_per_s"] = logged.rate();
}

}  // namespace quadtune
