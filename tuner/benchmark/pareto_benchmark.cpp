#include "tuner/benchmark/pareto_benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/join.hpp"
#include "tuner/benchmark/mo_test_functions.hpp"
#include "tuner/jobs/run_parts.hpp"
#include "tuner/optimizers/auto_search.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/pareto/hypervolume.hpp"
#include "tuner/pareto/nsga2.hpp"
#include "tuner/pareto/objective_terms.hpp"

namespace quadtune {

namespace fs = std::filesystem;

namespace {

constexpr const char* kParetoRunSchema = "quadtune-pareto-run/1";

/// The report's column order: ours first (the default survival, then the other), then the references.
const std::vector<std::string>& report_method_order() {
  static const std::vector<std::string> m{"nsga2-hv", "nsga2", "pagmo-nsga2", "optuna-nsga2", "optuna-tpe"};
  return m;
}

std::string pareto_method_label(const std::string& m) {
  if (m == "nsga2-hv") return "quadtune NSGA-II";
  if (m == "nsga2") return "quadtune NSGA-II, crowding survival";
  if (m == "pagmo-nsga2") return "pagmo NSGA-II";
  if (m == "optuna-nsga2") return "Optuna NSGA-II";
  if (m == "optuna-tpe") return "Optuna TPE";
  return m;
}

bool is_test_function_problem(const std::string& p) { return !is_pareto_job_problem(p); }

std::string hv_text(double v, int digits = 5) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

/// Holds a job problem's job and objective: TuningObjective keeps a reference to the job.
struct ParetoJobProblemState {
  JobSpec job;
  std::unique_ptr<TuningObjective> objective;
};

}  // namespace

nlohmann::json pareto_run_to_json(const ParetoRunFile& r) {
  nlohmann::json j = {{"schema", kParetoRunSchema},           {"problem", r.problem},
                      {"method", r.method},             {"budget", r.budget},
                      {"seed", r.seed},                 {"population", r.population},
                      {"evaluations", r.evaluations},   {"objectives", r.objectives},
                      {"front", r.front},               {"wall_s", r.wall_s}};
  if (r.swap_probability) j["swap_probability"] = *r.swap_probability;
  if (r.offspring) j["offspring"] = *r.offspring;
  return j;
}

ParetoRunFile pareto_run_from_json(const nlohmann::json& j) {
  auto field = [&](const char* k) -> const nlohmann::json& {
    if (!j.contains(k)) throw std::runtime_error(std::string("no \"") + k + "\" field");
    return j.at(k);
  };
  if (field("schema") != kParetoRunSchema)
    throw std::runtime_error("schema = " + field("schema").dump() + ": expected \"" + kParetoRunSchema + "\"");
  ParetoRunFile r;
  try {
    r.problem = field("problem").get<std::string>();
    r.method = field("method").get<std::string>();
    r.budget = field("budget").get<long>();
    r.seed = field("seed").get<std::uint64_t>();
    r.population = field("population").get<int>();
    if (j.contains("swap_probability")) r.swap_probability = j.at("swap_probability").get<double>();
    if (j.contains("offspring")) r.offspring = j.at("offspring").get<int>();
    r.evaluations = field("evaluations").get<long>();
    r.objectives = field("objectives").get<std::vector<std::string>>();
    r.front = field("front").get<std::vector<std::vector<double>>>();
    r.wall_s = field("wall_s").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("a field of the wrong type (") + e.what() + ")");
  }
  for (const auto& p : r.front)
    if (p.size() != r.objectives.size())
      throw std::runtime_error("a front point of " + std::to_string(p.size()) + " values; expected " +
                               std::to_string(r.objectives.size()) + " (the objectives)");
  return r;
}

std::optional<ParetoRunFile> read_pareto_run_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return pareto_run_from_json(nlohmann::json::parse(in));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void write_pareto_run_file(const fs::path& file, const ParetoRunFile& run) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << pareto_run_to_json(run).dump() << "\n";
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, file);
}

fs::path pareto_run_path(const fs::path& dir, const std::string& problem, long budget, const std::string& method,
                         std::uint64_t seed) {
  return dir / "runs" / (problem + "-b" + std::to_string(budget)) / (method + "-seed" + std::to_string(seed) + ".json");
}

const std::vector<std::string>& pareto_benchmark_problem_names() {
  static const std::vector<std::string> n{"zdt1", "zdt2", "zdt3", "dtlz2", "pc-p2p", "sc-helix"};
  return n;
}

bool is_pareto_job_problem(const std::string& name) { return name == "pc-p2p" || name == "sc-helix"; }

ParetoBenchProblem make_pareto_benchmark_problem(const std::string& name, const fs::path& jobs_dir, int threads) {
  ParetoBenchProblem p;
  p.name = name;
  if (is_pareto_job_problem(name)) {
    const fs::path file = jobs_dir / ("pareto-" + name + ".toml");
    auto state = std::make_shared<ParetoJobProblemState>();
    state->job = parse_job_file(file);
    if (state->job.aggregate.mode != ObjectiveMode::Pareto)
      throw std::invalid_argument(file.string() + ": objective.mode must be \"pareto\" for the Pareto benchmark");
    state->objective = std::make_unique<TuningObjective>(state->job, threads);
    p.dim = state->job.space.dim();
    for (ObjectiveTerm t : state->job.aggregate.objectives) p.objectives.push_back(objective_term_name(t));
    p.description = "the Pareto job " + file.filename().string() + " (" + std::to_string(p.dim) + " free gains; " +
                    join(p.objectives) + ")";
    TuningObjective* obj = state->objective.get();
    p.objective = [obj](const std::vector<Eigen::VectorXd>& points, std::vector<PointScore>& scores) {
      obj->evaluate_scores(points, scores);
    };
    p.owner = state;
    p.start = start_point(state->job);
    return p;
  }
  const auto& names = mo_test_problem_names();
  if (name == "constr" || std::find(names.begin(), names.end(), name) == names.end())
    throw std::invalid_argument("problem \"" + name + "\": expected one of " + join(pareto_benchmark_problem_names()));
  auto tp = std::make_shared<MoTestProblem>(make_mo_test_problem(name));
  p.dim = tp->dim;
  for (int k = 1; k <= tp->objectives; ++k) p.objectives.push_back("f" + std::to_string(k));
  p.description = name + " (n = " + std::to_string(tp->dim) + ", m = " + std::to_string(tp->objectives) + ")";
  p.objective = tp->objective();
  p.owner = tp;
  return p;
}

std::optional<std::string> ParetoBenchmarkOptions::validate() const {
  if (problems.empty()) return "--problems: empty; expected some of " + join(pareto_benchmark_problem_names());
  for (const auto& p : problems) {
    const auto& n = pareto_benchmark_problem_names();
    if (std::find(n.begin(), n.end(), p) == n.end())
      return "--problems: \"" + p + "\" is not a problem; expected " + join(n);
  }
  if (budgets.empty()) return "--budgets: empty; expected evaluation counts such as 1000,5000,20000";
  for (long b : budgets)
    if (b < kNsga2MinPopulation)
      return "--budgets: " + std::to_string(b) + " is below the smallest population (" +
             std::to_string(kNsga2MinPopulation) + ")";
  if (seeds < 1) return "--seeds = " + std::to_string(seeds) + ": must be at least 1";
  if (threads < 0) return "--threads = " + std::to_string(threads) + ": must be 0 (all cores) or more";
  if (out.empty()) return "--out: empty; expected a folder";
  return std::nullopt;
}

std::string pareto_nsga2_method(Nsga2Survival survival) {
  return survival == Nsga2Survival::Hypervolume ? "nsga2-hv" : "nsga2";
}

std::string pareto_default_method() { return pareto_nsga2_method(Nsga2Options{}.survival); }

ParetoRunFile run_nsga2_once(const ParetoBenchProblem& problem, long budget, std::uint64_t seed,
                             Nsga2Survival survival) {
  Nsga2Options o;
  o.population = nsga2_default_population(problem.dim, budget);
  o.survival = survival;
  if (budget < o.population)
    throw std::invalid_argument("budget " + std::to_string(budget) + " is below the population of " +
                                std::to_string(o.population) + " of " + problem.name);
  Nsga2 nsga(o, seed);
  StopCriteria stop;
  // N floor(budget / N), what the references spend (with offspring < N more could fit).
  stop.max_evaluations = (budget / o.population) * o.population;
  const ParetoResult r = nsga.minimize(problem.objective, problem.dim, static_cast<int>(problem.objectives.size()),
                                       std::nullopt, std::nullopt, stop, {});
  if (r.reason == StopReason::Failed) throw std::runtime_error(problem.name + " seed " + std::to_string(seed) + ": " + r.message);
  ParetoRunFile f;
  f.problem = problem.name;
  f.method = pareto_nsga2_method(survival);
  f.budget = budget;
  f.seed = seed;
  f.population = o.population;
  f.swap_probability = o.swap_probability;
  f.offspring = nsga2_offspring(o, o.population);
  f.evaluations = r.evaluations;
  f.objectives = problem.objectives;
  for (const FrontPoint& p : r.front) f.front.push_back(p.score.objectives);
  f.wall_s = r.elapsed_s;
  return f;
}

fs::path sum_optimum_path(const fs::path& dir, const std::string& problem) {
  return dir / "sum-optimum" / (problem + ".json");
}

ParetoRunFile run_sum_optimum_once(const ParetoBenchProblem& problem, long evaluations) {
  AutoOptions a;
  a.batch = 1;
  AutoSearch opt(a, 1);
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_objectives;
  const BatchObjective sum = [&](const std::vector<Eigen::VectorXd>& points, std::vector<double>& costs) {
    std::vector<PointScore> scores(points.size());
    problem.objective(points, scores);
    for (std::size_t i = 0; i < points.size(); ++i) {
      double c = 0.0;
      for (double o : scores[i].objectives) c += o;
      if (!scores[i].feasible()) {
        costs[i] = 1e6 + scores[i].violation;
        continue;
      }
      costs[i] = c;
      if (c < best) {
        best = c;
        best_objectives = scores[i].objectives;
      }
    }
  };
  StopCriteria stop;
  stop.max_evaluations = evaluations;
  const OptimizerResult r = opt.minimize(sum, problem.dim, problem.start, stop, {});
  if (r.reason == StopReason::Failed) throw std::runtime_error(problem.name + " sum optimum: " + r.message);
  ParetoRunFile f;
  f.problem = problem.name;
  f.method = "sum-optimum";
  f.budget = evaluations;
  f.seed = 1;
  f.evaluations = r.evaluations;
  f.objectives = problem.objectives;
  if (!best_objectives.empty()) f.front.push_back(best_objectives);
  f.wall_s = r.elapsed_s;
  return f;
}

FrontProximity front_proximity(const std::vector<std::vector<double>>& front, const std::vector<double>& point) {
  FrontProximity out;
  if (front.empty()) {
    out.distance = std::numeric_limits<double>::infinity();
    return out;
  }
  const std::size_t m = point.size();
  std::vector<double> lo(m, std::numeric_limits<double>::infinity()), hi(m, -std::numeric_limits<double>::infinity());
  for (const auto& p : front)
    for (std::size_t k = 0; k < m; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  out.distance = std::numeric_limits<double>::infinity();
  for (const auto& p : front) {
    bool no_worse = true, better = false;
    double d = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      no_worse = no_worse && p[k] <= point[k];
      better = better || p[k] < point[k];
      const double range = hi[k] > lo[k] ? hi[k] - lo[k] : 1.0;
      d = std::max(d, std::abs(p[k] - point[k]) / range);
    }
    out.dominated = out.dominated || (no_worse && better);
    out.distance = std::min(out.distance, d);
  }
  return out;
}

std::vector<ParetoRunFile> run_pareto_benchmark(const ParetoBenchmarkOptions& options) {
  if (const auto e = options.validate()) throw std::invalid_argument(*e);
  std::vector<ParetoRunFile> out;
  for (const std::string& name : options.problems) {
    std::optional<ParetoBenchProblem> problem;  // built on the first run that needs it: a job's set-up costs
    // The run in `file` when it is this one's (problem, method, budget, seed), else `run` on the
    // problem, written there; either way reported to on_run.
    // `population` > 0: the run must have been made with it (NSGA-II's, by the rule of now);
    // `nsga2`, when set: with its swap_probability and offspring (a file without them was made
    // with 0 and with lambda = its population).
    const auto run_or_read = [&](const fs::path& file, const std::string& method, long budget, std::uint64_t seed,
                                 const auto& population, const std::optional<Nsga2Options>& nsga2, const auto& run) {
      std::optional<ParetoRunFile> cached = read_pareto_run_file(file);
      if (cached && cached->problem == name && cached->method == method && cached->budget == budget &&
          cached->seed == seed && (cached->population <= 0 || cached->population == population()) &&
          (!nsga2 || (cached->swap_probability.value_or(0.0) == nsga2->swap_probability &&
                      cached->offspring.value_or(cached->population) ==
                          nsga2_offspring(*nsga2, cached->population)))) {
        cached->from_cache = true;
        if (options.on_run) options.on_run(*cached);
        return std::move(*cached);
      }
      // Missing, or another run's file under this name: run this one.
      if (!problem) problem = make_pareto_benchmark_problem(name, options.jobs_dir, options.threads);
      ParetoRunFile r = run(*problem);
      write_pareto_run_file(file, r);
      if (options.on_run) options.on_run(r);
      return r;
    };
    for (Nsga2Survival survival : options.survivals) {
      const std::string method = pareto_nsga2_method(survival);
      for (long budget : options.budgets)
        for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(options.seeds); ++seed)
          out.push_back(run_or_read(
              pareto_run_path(options.out, name, budget, method, seed), method, budget, seed,
              [&] {
                if (!problem) problem = make_pareto_benchmark_problem(name, options.jobs_dir, options.threads);
                return nsga2_default_population(problem->dim, budget);
              },
              Nsga2Options{},  // what run_nsga2_once runs with
              [&](const ParetoBenchProblem& p) { return run_nsga2_once(p, budget, seed, survival); }));
    }
    if (is_pareto_job_problem(name) && options.sum_optimum_evaluations > 0)
      (void)run_or_read(sum_optimum_path(options.out, name), "sum-optimum", options.sum_optimum_evaluations, 1,
                        [] { return 0; }, std::nullopt,
                        [&](const ParetoBenchProblem& p) { return run_sum_optimum_once(p, options.sum_optimum_evaluations); });
  }
  return out;
}

double median_of(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("median of no values");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

ParetoScores score_pareto_runs(const fs::path& dir, std::vector<std::string>* ignored) {
  std::map<std::string, std::vector<ParetoRunFile>> by_problem;
  ParetoScores scores;
  const fs::path runs = dir / "runs";
  if (fs::is_directory(runs)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(runs))
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());  // directory order is the file system's: fix one
    for (const fs::path& f : files) {
      const std::string fname = f.filename().string();
      if (fname.size() > 13 && fname.ends_with(".skipped.json")) {
        try {
          std::ifstream in(f);
          const nlohmann::json j = nlohmann::json::parse(in);
          scores.skipped.push_back({j.at("problem").get<std::string>(), j.at("method").get<std::string>(),
                                    j.at("budget").get<long>(), j.at("reason").get<std::string>()});
        } catch (const std::exception&) {
          if (ignored) ignored->push_back(f.string());
        }
        continue;
      }
      if (auto r = read_pareto_run_file(f))
        by_problem[r->problem].push_back(std::move(*r));
      else if (ignored)
        ignored->push_back(f.string());
    }
  }
  std::vector<std::string> order;
  for (const auto& n : pareto_benchmark_problem_names())
    if (by_problem.count(n)) order.push_back(n);
  for (const auto& [n, v] : by_problem)
    if (std::find(order.begin(), order.end(), n) == order.end()) order.push_back(n);

  for (const std::string& name : order) {
    std::vector<ParetoRunFile>& runs_of = by_problem[name];
    ParetoProblemScores ps;
    ps.problem = name;
    ps.objectives = runs_of.front().objectives;
    ps.runs = runs_of.size();
    const std::size_t m = ps.objectives.size();
    ps.nadir.assign(m, -std::numeric_limits<double>::infinity());
    bool any = false;
    for (const auto& r : runs_of) {
      if (r.objectives.size() != m)
        throw std::runtime_error(name + ": runs with " + std::to_string(m) + " and " +
                                 std::to_string(r.objectives.size()) + " objectives (" + r.method + " seed " +
                                 std::to_string(r.seed) + ")");
      for (const auto& p : r.front)
        for (std::size_t k = 0; k < m; ++k)
          if (std::isfinite(p[k])) {
            ps.nadir[k] = std::max(ps.nadir[k], p[k]);
            any = true;
          }
    }
    if (!any) ps.nadir.assign(m, 0.0);
    for (double z : ps.nadir) ps.reference.push_back(z + 0.1 * std::abs(z));
    // The protocol gives every method of a (problem, budget) the same population: a run left
    // from before a change of the population rule would compare unlike with like.
    std::map<long, const ParetoRunFile*> population_of;
    for (const auto& r : runs_of) {
      if (r.population <= 0) continue;
      const auto [it, first] = population_of.emplace(r.budget, &r);
      if (!first && it->second->population != r.population)
        throw std::runtime_error(
            name + " at " + std::to_string(r.budget) + " evaluations: runs with populations " +
            std::to_string(it->second->population) + " (" + it->second->method + " seed " +
            std::to_string(it->second->seed) + ") and " + std::to_string(r.population) + " (" + r.method + " seed " +
            std::to_string(r.seed) + "); every method must have the same population: delete the stale runs in " +
            (dir / "runs" / (name + "-b" + std::to_string(r.budget))).string() + " and make them again");
    }

    std::map<long, std::map<std::string, ParetoCell>> cells;
    std::map<long, std::map<std::string, std::vector<double>>> walls;
    std::sort(runs_of.begin(), runs_of.end(),
              [](const ParetoRunFile& a, const ParetoRunFile& b) { return a.seed < b.seed; });
    for (const auto& r : runs_of) {
      ParetoCell& c = cells[r.budget][r.method];
      c.method = r.method;
      c.seeds.push_back(r.seed);
      c.hypervolumes.push_back(hypervolume(r.front, ps.reference));
      walls[r.budget][r.method].push_back(r.wall_s);
    }
    for (auto& [budget, methods] : cells) {
      std::vector<ParetoCell> row;
      std::vector<std::string> morder = report_method_order();
      for (const auto& [mname, c] : methods)
        if (std::find(morder.begin(), morder.end(), mname) == morder.end()) morder.push_back(mname);
      for (const std::string& mname : morder) {
        auto it = methods.find(mname);
        if (it == methods.end()) continue;
        ParetoCell c = it->second;
        c.median = median_of(c.hypervolumes);
        c.min = *std::min_element(c.hypervolumes.begin(), c.hypervolumes.end());
        c.max = *std::max_element(c.hypervolumes.begin(), c.hypervolumes.end());
        c.wall_s_median = median_of(walls[budget][mname]);
        row.push_back(std::move(c));
      }
      ps.budgets.emplace_back(budget, std::move(row));
    }
    if (auto so = read_pareto_run_file(sum_optimum_path(dir, name)); so && !so->front.empty()) {
      long largest = 0;
      for (const auto& r : runs_of)
        if (r.method == pareto_default_method()) largest = std::max(largest, r.budget);
      SumOptimumCheck check;
      check.point = so->front.front();
      check.evaluations = so->evaluations;
      check.budget = largest;
      bool dominated = false;
      std::vector<double> distances;
      for (const auto& r : runs_of) {
        if (r.method != pareto_default_method() || r.budget != largest) continue;
        const FrontProximity fp = front_proximity(r.front, check.point);
        check.seeds.push_back({r.seed, fp});
        dominated = dominated || fp.dominated;
        distances.push_back(fp.distance);
      }
      if (!distances.empty()) {
        check.median_distance = median_of(distances);
        check.met = !dominated && check.median_distance <= 0.01;
        ps.sum_optimum = std::move(check);
      }
    }
    scores.problems.push_back(std::move(ps));
  }
  return scores;
}

namespace {

const ParetoCell* find_pareto_cell(const std::vector<ParetoCell>& row, const std::string& method) {
  for (const auto& c : row)
    if (c.method == method) return &c;
  return nullptr;
}

struct ParetoVerdict {
  std::string text;  ///< "MET", "NOT MET", "n/a (...)"
  bool met = false;
  bool applicable = false;
};

/// The target for one (problem, budget): ours' median against pagmo's median (test
/// functions) or against the better of Optuna's two samplers' medians (job problems).
ParetoVerdict pareto_target_verdict(const std::string& problem, const std::vector<ParetoCell>& row, std::string* against,
                                    const std::string& ours_method) {
  const ParetoCell* ours = find_pareto_cell(row, ours_method);
  if (!ours) return {"n/a (no quadtune runs)", false, false};
  double best = -std::numeric_limits<double>::infinity();
  std::string who;
  if (is_test_function_problem(problem)) {
    if (const ParetoCell* c = find_pareto_cell(row, "pagmo-nsga2")) {
      best = c->median;
      who = "pagmo NSGA-II median " + hv_text(c->median);
    }
  } else {
    for (const char* m : {"optuna-nsga2", "optuna-tpe"})
      if (const ParetoCell* c = find_pareto_cell(row, m); c && c->median > best) {
        best = c->median;
        who = pareto_method_label(m) + " median " + hv_text(c->median);
      }
  }
  if (who.empty()) return {"n/a (no reference runs)", false, false};
  if (against) *against = who;
  const bool met = ours->median >= best;
  return {met ? "MET" : "NOT MET", met, true};
}

}  // namespace

std::string pareto_report_markdown(const ParetoScores& scores, const std::string& machine,
                                   const std::string& commands) {
  std::ostringstream md;
  md << "# The Pareto benchmark: hypervolume at equal evaluations\n\n"
     << "Issue 28, item 4. Each cell is the median [min .. max] over the seeds (n = the number of seeds) "
        "of the exact hypervolume of a run's front, against one reference point per problem: "
        "r = z + 0.1 |z| per objective, z the nadir of every front of that problem (all methods, budgets "
        "and seeds; 1.1 z for positive z). Every method has the same population N per problem, spends "
        "N floor(budget / N) evaluations, starts from no given point, and reports the non-dominated "
        "feasible points of everything it evaluated. Generated by `quadtune bench-pareto` from the run files "
        "in runs/ (tuner/benchmark/pareto_benchmark.hpp); nothing in it is typed by hand.\n\n";

  // Targets first: the question the benchmark answers.
  md << "## Targets\n\n"
     << "quadtune's median hypervolume >= pagmo's NSGA-II median on the test functions, and >= the better "
        "of Optuna's two samplers' medians on the quadtune problems, at every budget.\n\n"
     << "| problem | budget | quadtune median | against | verdict |\n|---|---:|---:|---|---|\n";
  // The target rows of one quadtune method; every_cell keeps the cells it has no run in.
  const auto target_rows = [&](const std::string& method, bool every_cell) {
    int met = 0, applicable = 0;
    for (const auto& ps : scores.problems)
      for (const auto& [budget, row] : ps.budgets) {
        const ParetoCell* ours = find_pareto_cell(row, method);
        if (!ours && !every_cell) continue;
        std::string against;
        const ParetoVerdict v = pareto_target_verdict(ps.problem, row, &against, method);
        md << "| " << ps.problem << " | " << budget << " | " << (ours ? hv_text(ours->median) : "") << " | "
           << against << " | " << (v.applicable ? "**" + v.text + "**" : v.text) << " |\n";
        applicable += v.applicable ? 1 : 0;
        met += v.met ? 1 : 0;
      }
    return std::pair{met, applicable};
  };
  const auto [met, applicable] = target_rows(pareto_default_method(), true);
  md << "\n" << met << " of " << applicable << " (problem, budget) targets with reference runs met.\n\n";
  // The other survival, where it was run: the same targets, its own verdicts.
  const Nsga2Survival other_survival =
      Nsga2Options{}.survival == Nsga2Survival::Hypervolume ? Nsga2Survival::Crowding : Nsga2Survival::Hypervolume;
  const std::string other = pareto_nsga2_method(other_survival);
  bool any_other = false;
  for (const auto& ps : scores.problems)
    for (const auto& [budget, row] : ps.budgets) any_other = any_other || find_pareto_cell(row, other);
  if (any_other) {
    const std::string survival_name{nsga2_survival_table().name(other_survival)};
    md << "The same targets for quadtune's NSGA-II with `survival = \"" << survival_name << "\"` (method " << other
       << "):\n\n"
       << "| problem | budget | " << other << " median | against | verdict |\n|---|---:|---:|---|---|\n";
    const auto [other_met, other_applicable] = target_rows(other, false);
    md << "\n" << other_met << " of " << other_applicable << " met with the " << survival_name << " survival.\n\n";
  }

  md << "## Hypervolume per problem and budget\n\n";
  for (const auto& ps : scores.problems) {
    md << "### " << ps.problem << "\n\n"
       << "Objectives " << join(ps.objectives) << "; nadir of all " << ps.runs << " runs' fronts (";
    for (std::size_t k = 0; k < ps.nadir.size(); ++k) md << (k ? ", " : "") << hv_text(ps.nadir[k], 6);
    md << "), reference point (";
    for (std::size_t k = 0; k < ps.reference.size(); ++k) md << (k ? ", " : "") << hv_text(ps.reference[k], 6);
    md << ").\n\n";
    std::vector<std::string> methods;
    for (const auto& [b, row] : ps.budgets)
      for (const auto& c : row)
        if (std::find(methods.begin(), methods.end(), c.method) == methods.end()) methods.push_back(c.method);
    std::vector<std::string> sorted;
    for (const auto& m : report_method_order())
      if (std::find(methods.begin(), methods.end(), m) != methods.end()) sorted.push_back(m);
    for (const auto& m : methods)
      if (std::find(sorted.begin(), sorted.end(), m) == sorted.end()) sorted.push_back(m);
    md << "| budget |";
    for (const auto& m : sorted) md << " " << pareto_method_label(m) << " |";
    md << "\n|---:|";
    for (std::size_t i = 0; i < sorted.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& [budget, row] : ps.budgets) {
      md << "| " << budget << " |";
      for (const auto& m : sorted) {
        const ParetoCell* c = find_pareto_cell(row, m);
        if (!c) {
          bool skipped = false;
          for (const auto& s : scores.skipped) skipped |= s.problem == ps.problem && s.method == m && s.budget == budget;
          md << (skipped ? " skipped (below) |" : " — |");
          continue;
        }
        md << " " << hv_text(c->median) << " [" << hv_text(c->min) << " .. " << hv_text(c->max) << "] n=" << c->hypervolumes.size()
           << ", " << hv_text(c->wall_s_median, 3) << " s |";
      }
      md << "\n";
    }
    md << "\n";
  }
  md << "Times are each method's median wall time per run (quadtune's NSGA-II: the optimizer's own clock; "
        "the references: the run inside their program, their overheads included).\n\n";
  bool any_sum = false;
  for (const auto& ps : scores.problems) any_sum = any_sum || ps.sum_optimum.has_value();
  if (any_sum) {
    md << "## The single-objective optimum of the same terms' sum\n\n"
       << "Target: the optimum of the unweighted sum of a job problem's objectives (sum-optimum/<problem>.json: "
          "`auto`, Subplex from the base gains then BIPOP-CMA-ES) is dominated by no point of quadtune's NSGA-II "
          "fronts at the largest budget, and lies within 1 % of the front's range of it (the median over the "
          "seeds of min over front points p of max_k |p_k - s_k| / range_k).\n\n"
       << "| problem | optimum's objectives | its sum | evaluations | NSGA-II budget | dominated by a front point | "
          "distance per seed | median | verdict |\n|---|---|---:|---:|---:|---|---|---:|---|\n";
    for (const auto& ps : scores.problems) {
      if (!ps.sum_optimum) continue;
      const SumOptimumCheck& c = *ps.sum_optimum;
      double total = 0.0;
      std::string point, per_seed;
      for (std::size_t k = 0; k < c.point.size(); ++k) {
        point += (k ? ", " : "") + ps.objectives[k] + " " + hv_text(c.point[k], 6);
        total += c.point[k];
      }
      bool dominated = false;
      for (const auto& sd : c.seeds) {
        per_seed += (per_seed.empty() ? "" : ", ") + hv_text(100.0 * sd.proximity.distance, 3) + " %";
        dominated = dominated || sd.proximity.dominated;
      }
      md << "| " << ps.problem << " | " << point << " | " << hv_text(total, 6) << " | " << c.evaluations << " | "
         << c.budget << " | " << (dominated ? "yes" : "no") << " | " << per_seed << " | "
         << hv_text(100.0 * c.median_distance, 3) << " % | **" << (c.met ? "MET" : "NOT MET") << "** |\n";
    }
    md << "\n";
  }
  if (!scores.skipped.empty()) {
    md << "## Budgets left out\n\n";
    for (const auto& s : scores.skipped)
      md << "- " << s.problem << ", " << pareto_method_label(s.method) << ", budget " << s.budget << ": " << s.reason << "\n";
    md << "\n";
  }
  md << "## Machine\n\n```\n" << machine << (machine.ends_with("\n") ? "" : "\n") << "```\n\n"
     << "## Commands\n\n```\n" << commands << (commands.ends_with("\n") ? "" : "\n") << "```\n";
  return md.str();
}

nlohmann::json pareto_scores_to_json(const ParetoScores& scores) {
  nlohmann::json j = {{"schema", "quadtune-pareto-scores/1"}, {"problems", nlohmann::json::array()},
                      {"skipped", nlohmann::json::array()}};
  for (const auto& ps : scores.problems) {
    nlohmann::json p = {{"problem", ps.problem}, {"objectives", ps.objectives}, {"nadir", ps.nadir},
                        {"reference", ps.reference}, {"runs", ps.runs}, {"budgets", nlohmann::json::array()}};
    for (const auto& [budget, row] : ps.budgets) {
      nlohmann::json b = {{"budget", budget}, {"methods", nlohmann::json::array()}};
      std::string against;
      const ParetoVerdict v = pareto_target_verdict(ps.problem, row, &against, pareto_default_method());
      b["target"] = {{"method", pareto_default_method()}, {"verdict", v.text}, {"against", against}};
      for (const auto& c : row)
        b["methods"].push_back({{"method", c.method}, {"seeds", c.seeds}, {"hypervolume", c.hypervolumes},
                                {"median", c.median}, {"min", c.min}, {"max", c.max},
                                {"wall_s_median", c.wall_s_median}});
      p["budgets"].push_back(std::move(b));
    }
    if (ps.sum_optimum) {
      const SumOptimumCheck& c = *ps.sum_optimum;
      nlohmann::json seeds = nlohmann::json::array();
      for (const auto& sd : c.seeds)
        seeds.push_back({{"seed", sd.seed}, {"dominated", sd.proximity.dominated}, {"distance", sd.proximity.distance}});
      p["sum_optimum"] = {{"objectives", c.point}, {"evaluations", c.evaluations}, {"budget", c.budget},
                          {"seeds", seeds}, {"median_distance", c.median_distance}, {"met", c.met}};
    }
    j["problems"].push_back(std::move(p));
  }
  for (const auto& s : scores.skipped)
    j["skipped"].push_back({{"problem", s.problem}, {"method", s.method}, {"budget", s.budget}, {"reason", s.reason}});
  return j;
}

}  // namespace quadtune
