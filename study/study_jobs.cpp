#include "study/study_jobs.hpp"

#include <filesystem>
#include <map>
#include <string_view>

#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_schema.hpp"
#include "tuner/jobs/job_writer.hpp"

namespace quadtune {

// A named namespace, not an anonymous one: study/ is compiled in unity batches.
namespace study_jobs_detail {

/// "tuning of PC on p2p-T, paper profile (quick budget), optimizer seed 2 of 3": what a job's
/// first comment line says after its kind.
std::string what_of(const StudyOptions& o, const StudyJob& job) {
  std::string s = std::string(controller_kind_label(job.controller)) + " on " +
                  std::string(task_kind_name(job.task)) + "-T, " + job.profile + " profile" +
                  (o.quick ? " (quick budget)" : "");
  if (job.repeat > 1) s += ", optimizer seed " + std::to_string(job.repeat) + " of " + std::to_string(o.seeds);
  return s;
}

const char* kRerun = "Rerun alone with: quadtune tune <this file> --out DIR";

/// TG's job: the untuned gains, every gain free in the default bounds, the profile's T
/// reference on the nominal plant, cuckoo search for the study's generations.
JobSpec tg_spec(const StudyOptions& o, const StudyJob& job) {
  JobSpec j;
  j.name = job.name;
  j.seed = job.seed;
  j.output = std::filesystem::path("runs") / job.name;
  // The job files live in DIR/jobs, the untuned gains they start from in DIR/gains/untuned.
  j.base_dir = "jobs";
  j.controller = job.controller;
  j.base_gains = job.untuned;
  j.base_gains_source =
      (std::filesystem::path("gains") / "untuned" / (std::string(controller_kind_name(job.controller)) + ".json"))
          .string();
  j.space = default_search_space(j.base_gains, j.base_gains.names, ControllerTable{}.bounds_factor,
                                 ControllerTable{}.scale);
  Scenario s;
  s.task.kind = job.task;
  s.task.traj = TrajMode::T;
  apply_profile(s, job.profile == "paper" ? Profile::Paper : Profile::Default);
  j.scenarios = {{"nominal", s, 1.0}};
  j.algorithm = "csa";
  j.optimizer.cuckoo.nests = o.nests;
  j.optimizer.cuckoo.pa = o.pa;
  j.optimizer.seed = j.seed;
  j.optimizer.dim = j.space.dim();
  j.budget.max_generations = o.effective_generations();
  j.validation.runs = 0;
  return j;
}

std::string text_of(const JobSpec& j, const std::string& comment) {
  JobTomlOptions w;
  w.comment = comment;
  return job_toml(j, w);
}

}  // namespace study_jobs_detail

std::string study_tg_job_text(const StudyOptions& o, const StudyJob& job) {
  using namespace study_jobs_detail;
  return text_of(tg_spec(o, job), "quadtune reproduce: tuning of " + what_of(o, job) + ".\n" + kRerun +
                                      "\nThe study scores every gain set on its own cases; no per-tuning validation.");
}

std::string study_auto_job_text(const StudyOptions& o, const StudyJob& job, long evaluations) {
  using namespace study_jobs_detail;
  JobSpec j = tg_spec(o, job);
  j.algorithm = "auto";
  j.optimizer = OptimizerOptions{};
  j.optimizer.seed = j.seed;
  j.optimizer.dim = j.space.dim();
  j.budget = StopCriteria{};
  j.budget.max_evaluations = evaluations;
  return text_of(j, "quadtune reproduce: tuning by auto (TG-A, the comparison) of " + what_of(o, job) + ".\n" +
                        kRerun + "\nThe study scores every gain set on its own cases; no per-tuning validation.");
}

namespace study_jobs_detail {

/// TG-R's job without its comment: TG's with the perturbed scenario crossed with the study's
/// uncertainty set, the CVaR of the worst quarter, Theorem 1 for PC; `theorem1` gets the
/// comment line that says so (empty for the other controllers).
JobSpec robust_spec(const StudyOptions& o, const StudyJob& job, std::uint64_t draws_seed, std::string& theorem1) {
  JobSpec j = tg_spec(o, job);
  const Scenario base = j.scenarios.front().scenario;
  Scenario perturbed = base;
  perturbed.plant = PlantCase::Perturbed;
  perturbed.seed = o.seed;
  j.scenarios = {{"perturbed", perturbed, 1.0}};

  j.uncertainty.samples = o.robust_draws;
  j.uncertainty.seed = draws_seed;
  auto uniform = [](double rel) {
    DistributionOptions d;
    d.kind = DistributionKind::Uniform;
    d.fraction = rel;
    return d;
  };
  DistributionOptions b;
  b.kind = DistributionKind::Normal;
  b.sd = 0.05;
  DistributionOptions wind;
  wind.kind = DistributionKind::Uniform;
  wind.relative = false;
  wind.lo = -1.5;
  wind.hi = 1.5;
  const std::map<std::string_view, DistributionOptions> set = {
      {"m", uniform(0.25)},   {"Ixx", uniform(0.25)}, {"Iyy", uniform(0.25)}, {"Izz", uniform(0.25)},
      {"b", b},               {"k1e", uniform(0.5)},  {"wind_x", wind},       {"wind_y", wind},
  };
  for (const UncertainTarget& t : uncertain_targets())  // the reader's order
    if (const auto it = set.find(t.key); it != set.end())
      j.uncertainty.parameters.push_back(uncertain_parameter(t.key, it->second, base));

  j.aggregate.kind = AggregateKind::CVaR;
  j.aggregate.alpha = 0.75;
  theorem1.clear();
  if (job.controller == ControllerKind::PC) {
    j.constraints.theorem1 = true;
    j.constraints.theorem1_mass_range = false;
    theorem1 = "\nTheorem 1 at the drawn masses only, as when the committed study was made (docs/reproduce.md).";
  }
  j.budget = StopCriteria{};
  j.budget.max_evaluations = o.effective_robust_evaluations();
  j.validation.seed = draws_seed + 1;
  return j;
}

}  // namespace study_jobs_detail

std::string study_robust_job_text(const StudyOptions& o, const StudyJob& job, std::uint64_t draws_seed) {
  using namespace study_jobs_detail;
  std::string theorem1;
  const JobSpec j = robust_spec(o, job, draws_seed, theorem1);
  return text_of(j, "quadtune reproduce: robust tuning (TG-R) of " + what_of(o, job) + ".\n" +
                        "The paper's perturbed plant crossed with " + std::to_string(o.robust_draws) +
                        " draws of the true vehicle and a wind (docs/reproduce.md#robustness).\n" + kRerun +
                        theorem1 +
                        "\nThe study validates every gain set on the same held-out draw ([validation] seed); "
                        "none here.");
}

std::string study_pareto_job_text(const StudyOptions& o, const StudyJob& job, bool robust, std::uint64_t draws_seed,
                                  long evaluations) {
  using namespace study_jobs_detail;
  std::string theorem1;
  JobSpec j = robust ? robust_spec(o, job, draws_seed, theorem1) : tg_spec(o, job);
  // The hover power every gain set pays would otherwise be most of the electrical objective
  // and flatten the front (docs/pareto.md).
  for (JobScenario& s : j.scenarios) s.scenario.cost.electrical = ElectricalTerm::AboveHover;
  j.aggregate.mode = ObjectiveMode::Pareto;
  j.aggregate.objectives = {ObjectiveTerm::Tracking, ObjectiveTerm::Electrical};
  j.algorithm = "nsga2";
  j.optimizer = OptimizerOptions{};
  j.optimizer.seed = j.seed;
  j.optimizer.dim = j.space.dim();
  j.budget = StopCriteria{};
  j.budget.max_evaluations = evaluations;
  j.validation = ValidationOptions{};
  j.validation.runs = 0;
  const std::string problem =
      robust ? "TG-R's problem: the paper's perturbed plant crossed with " + std::to_string(o.robust_draws) +
                   " draws of the true vehicle and a wind, the CVaR of each objective over them" + theorem1
             : std::string("TG's problem: the nominal plant");
  return text_of(j, "quadtune reproduce --pareto: the front of tracking against above-hover electrical power of " +
                        what_of(o, job) + ".\n" + problem + " (docs/reproduce.md#the-powertracking-fronts).\n" +
                        kRerun + "\nNo per-run validation: the study compares the fronts.");
}

}  // namespace quadtune
