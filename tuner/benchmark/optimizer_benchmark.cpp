#include "tuner/benchmark/optimizer_benchmark.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/join.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/benchmark/test_functions.hpp"
#include "tuner/evaluation/thread_pool.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace quadtune {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool is_test_function(const std::string& name) {
  const auto& names = test_function_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

bool is_deterministic(const std::string& algorithm) {
  const auto& d = deterministic_algorithms();
  return std::find(d.begin(), d.end(), algorithm) != d.end();
}

double finite_or_max(double v) { return std::isfinite(v) ? v : std::numeric_limits<double>::max(); }
double from_finite(double v) { return v == std::numeric_limits<double>::max() ? kInf : v; }

/// The cache's identity of a run: a cached file answers only the run it was written for.
nlohmann::json run_key(const OptimizerBenchmarkOptions& o, const std::string& description,
                       const std::string& algorithm, std::uint64_t seed) {
  return {{"problem", o.problem}, {"description", description}, {"algorithm", algorithm},
          {"seed", seed},         {"budget", o.budget},          {"dim", o.dim},
          {"shift", o.shift}};
}

nlohmann::json run_to_json(const BenchmarkRun& r, const nlohmann::json& key) {
  nlohmann::json trace = nlohmann::json::array();
  for (const TracePoint& p : r.trace) trace.push_back({p.evaluations, p.best, p.seconds});
  return {{"key", key},
          {"best", finite_or_max(r.best)},
          {"evaluations", r.evaluations},
          {"stop_reason", r.stop_reason},
          {"message", r.message},
          {"wall_s", r.wall_s},
          {"trace", trace}};
}

/// run_to_json's inverse; throws on a malformed one.
BenchmarkRun run_from_json(const nlohmann::json& j) {
  const nlohmann::json& key = j.at("key");
  BenchmarkRun r;
  r.algorithm = key.at("algorithm").get<std::string>();
  r.seed = key.at("seed").get<std::uint64_t>();
  r.best = from_finite(j.at("best").get<double>());
  r.evaluations = j.at("evaluations").get<long>();
  r.stop_reason = j.at("stop_reason").get<std::string>();
  r.message = j.at("message").get<std::string>();
  r.wall_s = j.at("wall_s").get<double>();
  for (const auto& p : j.at("trace"))
    r.trace.push_back({p.at(0).get<long>(), from_finite(p.at(1).get<double>()), p.at(2).get<double>()});
  return r;
}

std::optional<BenchmarkRun> cached_run(const std::filesystem::path& file, const nlohmann::json& key) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("key") != key) return std::nullopt;
    BenchmarkRun r = run_from_json(j);
    r.from_cache = true;
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable (cut short by a kill before the rename could not be): run again
  }
}

/// Written to a temporary file and renamed, so the cache never holds half a run.
void save_run(const std::filesystem::path& file, const nlohmann::json& j) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << j.dump() << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

std::string default_base_gains(const std::string& controller, const std::string& gains_dir) {
  if (!gains_dir.empty()) {
    const std::filesystem::path f = std::filesystem::path(gains_dir) / (controller + ".json");
    if (std::filesystem::exists(f)) return f.string();
  }
  return "paper";
}

/// "untuned/pc.json" for <...>/untuned/pc.json in gains_dir <...>/untuned.
std::string within_gains_dir(const std::string& gains_dir, const std::string& file) {
  std::filesystem::path d = std::filesystem::path(gains_dir).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  return (d.filename() / std::filesystem::path(file).filename()).string();
}

/// The base gains a tuning problem starts from: "paper" or a file.
std::string base_gains_of(const OptimizerBenchmarkOptions& o) {
  const auto tp = tuning_problem(o.problem);
  if (!tp) return "paper";
  return o.base_gains.empty() ? default_base_gains(tp->controller, o.gains_dir) : o.base_gains;
}

/// The problem one run minimises: a fresh batch objective per run (TuningObjective keeps
/// scratch space, so runs on different workers must not share one).
class Problem {
 public:
  /// `referenced`: the base gains' text by path, for a process that must not read files
  /// (bench-optimizers --mpi); null: read them.
  explicit Problem(const OptimizerBenchmarkOptions& o, const ReferencedFiles* referenced = nullptr) {
    if (const auto tp = tuning_problem(o.problem)) {
      const std::string gains = base_gains_of(o);
      job_ = std::make_unique<JobSpec>(parse_job_text(job_text(*tp, gains), "bench-optimizers " + o.problem, ".", referenced));
      dim_ = job_->space.dim();
      cases_ = CaseSet::for_tuning(*job_).size();
      // Log bounds [g0/10, 10 g0]: the centre of the cube is g0.
      x0_ = Eigen::VectorXd::Constant(dim_, 0.5);
      // The gains folder's own file is named within it, not by where this checkout is: the
      // description is part of a cached run's key, and cached runs must stay valid in a clone
      // elsewhere (bench/results/optimizers-suite/runs).
      const std::string g0 = o.base_gains.empty() && gains != "paper" ? within_gains_dir(o.gains_dir, gains)
                                                                       : job_->base_gains_source;
      description_ = tp->description + "; " + std::to_string(dim_) +
                     " gains in log bounds [g0/10, 10 g0] around g0 = " + g0 + "; start point g0";
    } else {
      f_ = make_test_function(o.problem, o.dim);
      f_.shift = Eigen::VectorXd::Constant(o.dim, o.shift * 0.5 * (f_.upper - f_.lower));
      dim_ = o.dim;
      std::ostringstream d;
      d << o.problem << " in " << o.dim << " dimensions on [" << f_.lower << ", " << f_.upper
        << "]^D, minimiser shifted by " << o.shift << " of the half-width (f* = 0); no start point";
      description_ = d.str();
    }
  }

  int dim() const { return dim_; }
  bool relative_targets() const { return job_ != nullptr; }
  /// A tuning problem's scenarios x draws (CaseSet); a test function's one.
  std::size_t cases_per_evaluation() const { return cases_; }
  const std::optional<Eigen::VectorXd>& x0() const { return x0_; }
  const std::string& description() const { return description_; }

  /// Calls `body` with a batch objective valid for the duration of the call.
  template <class Body>
  void with_objective(Body&& body) const {
    if (job_) {
      TuningObjective objective(*job_, 1);
      body(BatchObjective([&objective](const std::vector<Eigen::VectorXd>& pts, std::vector<double>& costs) {
        objective.evaluate(pts, costs);
      }));
    } else {
      const TestFunction& f = f_;
      body(BatchObjective([&f](const std::vector<Eigen::VectorXd>& pts, std::vector<double>& costs) {
        for (std::size_t i = 0; i < pts.size(); ++i) costs[i] = f(pts[i]);
      }));
    }
  }

 private:
  static std::string job_text(const TuningProblem& p, const std::string& base_gains) {
    // A TOML literal string: the path is taken as written (no escapes).
    std::string t = "name = \"bench-optimizers-" + p.name + "\"\nseed = 1\noutput = \"bench-optimizers\"\n"
                    "[controller]\nkind = \"" + p.controller + "\"\nbase_gains = '" + base_gains + "'\n"
                    "bounds_factor = 10\nscale = \"log\"\n"
                    "[task]\nkind = \"" + p.task + "\"\ntraj = \"T\"\nprofile = \"paper\"\n";
    if (!p.robust) {
      t += "[[scenarios]]\nplant = \"nominal\"\n";
    } else {
      // data/jobs/robust-uncertain-pc-p2p.toml's problem.
      t += "[[scenarios]]\nlabel = \"perturbed\"\nplant = \"perturbed\"\n"
           "[uncertainty]\nsamples = 8\nseed = 7\n"
           "m = { dist = \"uniform\", rel = 0.25 }\nIxx = { dist = \"uniform\", rel = 0.25 }\n"
           "Iyy = { dist = \"uniform\", rel = 0.25 }\nIzz = { dist = \"uniform\", rel = 0.25 }\n"
           "b = { dist = \"normal\", rel_sd = 0.05 }\nk1e = { dist = \"uniform\", rel = 0.5 }\n"
           "wind_x = { dist = \"uniform\", range = [-1.5, 1.5] }\nwind_y = { dist = \"uniform\", range = [-1.5, 1.5] }\n"
           "[objective]\naggregate = \"cvar\"\ncvar_level = 0.75\n"
           "[constraints]\ntheorem1 = true\n";
    }
    return t + "[budget]\nmax_evaluations = 1000\n";  // unused: the benchmark sets its own budget
  }

  std::unique_ptr<JobSpec> job_;
  TestFunction f_;
  int dim_ = 0;
  std::optional<Eigen::VectorXd> x0_;
  std::string description_;
  std::size_t cases_ = 1;
};

BenchmarkRun run_one(const Problem& problem, const std::string& algorithm, std::uint64_t seed,
                     long budget) {
  BenchmarkRun run;
  run.algorithm = algorithm;
  run.seed = seed;
  run.best = kInf;
  AlgorithmSpec spec = parse_algorithm_spec(algorithm);
  spec.options.seed = seed;
  // As a tuning job would run it: auto's default batch by the problem's cases per evaluation.
  spec.options.portfolio = resolve_auto_batch(spec.options.portfolio, problem.cases_per_evaluation());
  std::unique_ptr<Optimizer> optimizer = make_optimizer(spec.name, spec.options);
  StopCriteria stop;
  stop.max_evaluations = budget;
  problem.with_objective([&](const BatchObjective& inner) {
    const auto t0 = std::chrono::steady_clock::now();
    long n = 0;
    double best = kInf;
    // Traces every evaluation in batch order (NaN counts as +inf, as for the optimizers).
    const BatchObjective traced = [&](const std::vector<Eigen::VectorXd>& pts, std::vector<double>& costs) {
      inner(pts, costs);
      // A batch's points share its end time: that is when their costs were known.
      const double at = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (double c : costs) {
        ++n;
        const double v = std::isnan(c) ? kInf : c;
        if (v < best) {
          best = v;
          run.trace.push_back({n, v, at});
        }
      }
    };
    const OptimizerResult r = optimizer->minimize(traced, problem.dim(), problem.x0(), stop, {});
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.best = best;
    run.evaluations = n;
    run.stop_reason = stop_reason_name(r.reason);
    run.message = r.message;
  });
  return run;
}

double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

/// An algorithm label as a file name: "auto/batch=8" -> "auto+batch=8".
std::string file_name_of(std::string label) {
  std::replace(label.begin(), label.end(), '/', '+');
  return label;
}

}  // namespace

const std::vector<std::string>& tuning_problem_names() {
  static const std::vector<std::string> names{"pc-p2p",   "wc-p2p",   "mc-p2p",   "sc-p2p",       "pc-helix",
                                              "wc-helix", "mc-helix", "sc-helix", "robust-pc-p2p"};
  return names;
}

std::optional<TuningProblem> tuning_problem(const std::string& name) {
  const auto& names = tuning_problem_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  TuningProblem p;
  p.name = name;
  p.robust = name.rfind("robust-", 0) == 0;
  const std::string rest = p.robust ? name.substr(7) : name;
  const auto dash = rest.find('-');
  p.controller = rest.substr(0, dash);
  p.task = rest.substr(dash + 1);
  std::string upper = p.controller;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  p.description = upper + " on " + p.task + "-T, paper profile (yaw steps, no feed-forward), " +
                  (p.robust ? "8 drawn vehicles and winds (perturbed plant), CVaR 0.75, Theorem 1 enforced; cost "
                              "the CVaR of L"
                            : "nominal plant; cost L");
  return p;
}

const std::vector<std::string>& deterministic_algorithms() {
  static const std::vector<std::string> names{"GN_DIRECT", "GN_DIRECT_L",   "GN_MLSL_LDS",    "LN_SBPLX",
                                              "LN_NELDERMEAD", "LN_BOBYQA", "LN_COBYLA", "LN_NEWUOA_BOUND"};
  return names;
}

double best_at_time(const BenchmarkRun& run, double seconds) {
  double best = kInf;
  for (const TracePoint& p : run.trace) {
    if (p.seconds > seconds) break;
    best = p.best;
  }
  return best;
}

std::optional<std::string> OptimizerBenchmarkOptions::validate() const {
  if (!tuning_problem(problem) && !is_test_function(problem))
    return "problem = " + problem + ": expected one of " + join(tuning_problem_names()) + ", " +
           join(test_function_names());
  if (is_test_function(problem)) {
    if (dim < 1) return "dim = " + std::to_string(dim) + ": must be at least 1";
    if (problem == "rosenbrock" && dim < 2)
      return "dim = " + std::to_string(dim) + ": rosenbrock needs at least 2";
    if (!(std::abs(shift) <= 1.0)) return "shift = " + std::to_string(shift) + ": must be in [-1, 1]";
  }
  if (budget < 1) return "budget = " + std::to_string(budget) + ": must be at least 1";
  if (seeds < 1) return "seeds = " + std::to_string(seeds) + ": must be at least 1";
  if (threads < 0) return "threads = " + std::to_string(threads) + ": must be >= 0 (0 = all cores)";
  for (const std::string& a : algorithms) {
    AlgorithmSpec spec;
    try {
      spec = parse_algorithm_spec(a);
    } catch (const std::invalid_argument& e) {
      return std::string("algorithms: ") + e.what();
    }
    const OptimizerEntry* e = find_optimizer(spec.name);
    if (e->pareto()) return "algorithms: " + a + ": a multi-objective algorithm; bench-pareto runs it";
    StopCriteria b;
    b.max_evaluations = budget;
    if (e->check_budget)
      if (auto err = e->check_budget(spec.options, b)) return "algorithms: " + a + ": " + *err;
  }
  return std::nullopt;
}

std::vector<std::string> default_benchmark_algorithms() {
  std::vector<std::string> names{"csa"};
  for (const std::string& a : nlopt_algorithm_names())
    if (a != "LN_NEWUOA_BOUND") names.push_back(a);
  return names;
}

std::optional<long> evaluations_to_reach(const BenchmarkRun& run, double target) {
  for (const TracePoint& p : run.trace)
    if (p.best <= target) return p.evaluations;
  return std::nullopt;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  if (frac == 0.0 || !std::isfinite(values[hi])) return values[lo];
  return values[lo] + frac * (values[hi] - values[lo]);
}

std::vector<EcdfPoint> ecdf_of(std::vector<long> hits, long pairs, long budget) {
  std::sort(hits.begin(), hits.end());
  std::vector<EcdfPoint> out;
  if (pairs == 0) return out;
  const double scale = 1.0 / static_cast<double>(pairs);
  std::size_t i = 0;
  auto count_upto = [&](long e) {
    while (i < hits.size() && hits[i] <= e) ++i;
    return static_cast<double>(i) * scale;
  };
  out.push_back({1, count_upto(1)});
  while (i < hits.size()) {
    const long e = hits[i];
    out.push_back({e, count_upto(e)});
  }
  if (out.back().evaluations < budget) out.push_back({budget, out.back().fraction});
  return out;
}

std::vector<EcdfPoint> OptimizerBenchmarkResult::ecdf(const std::string& algorithm) const {
  std::vector<long> hits;
  long pairs = 0;
  for (const BenchmarkRun& r : runs) {
    if (r.algorithm != algorithm) continue;
    for (double t : targets) {
      ++pairs;
      if (auto e = evaluations_to_reach(r, t)) hits.push_back(*e);
    }
  }
  return ecdf_of(std::move(hits), pairs, options.budget);
}

std::string benchmark_task_setup(const OptimizerBenchmarkOptions& o, const std::vector<std::size_t>& runs) {
  nlohmann::json j = {{"problem", o.problem}, {"dim", o.dim},     {"shift", o.shift},
                      {"budget", o.budget},   {"seeds", o.seeds}, {"algorithms", o.algorithms},
                      {"runs", runs}};
  // The base gains by name and text: the process that runs a task reads no file.
  const std::string gains = base_gains_of(o);
  j["base_gains"] = gains;
  if (gains != "paper") {
    std::filesystem::path p(gains);
    if (p.is_relative()) p = std::filesystem::path(".") / p;  // as parse_job_text resolves it
    std::ifstream in(p, std::ios::binary);
    if (!in) throw std::runtime_error(gains + ": cannot read the base gains");
    std::stringstream text;
    text << in.rdbuf();
    j["referenced"] = {{p.lexically_normal().string(), text.str()}};
  }
  return j.dump();
}

std::string run_benchmark_task(const std::string& setup, std::size_t i) {
  const nlohmann::json j = nlohmann::json::parse(setup);
  OptimizerBenchmarkOptions o;
  o.problem = j.at("problem").get<std::string>();
  o.dim = j.at("dim").get<int>();
  o.shift = j.at("shift").get<double>();
  o.budget = j.at("budget").get<long>();
  o.seeds = j.at("seeds").get<int>();
  o.algorithms = j.at("algorithms").get<std::vector<std::string>>();
  o.base_gains = j.at("base_gains").get<std::string>();
  ReferencedFiles referenced;
  if (j.contains("referenced")) referenced = j.at("referenced").get<ReferencedFiles>();
  const Problem problem(o, &referenced);
  const std::size_t k = j.at("runs").at(i).get<std::size_t>(), K = static_cast<std::size_t>(o.seeds);
  const std::string& algorithm = o.algorithms.at(k / K);
  const auto seed = static_cast<std::uint64_t>(k % K + 1);
  const BenchmarkRun run = run_one(problem, algorithm, seed, o.budget);
  return run_to_json(run, run_key(o, problem.description(), algorithm, seed)).dump();
}

OptimizerBenchmarkResult run_optimizer_benchmark(const OptimizerBenchmarkOptions& options) {
  if (auto err = options.validate()) throw std::invalid_argument(*err);
  const auto t0 = std::chrono::steady_clock::now();
  OptimizerBenchmarkResult res;
  res.options = options;
  if (res.options.algorithms.empty()) res.options.algorithms = default_benchmark_algorithms();
  const OptimizerBenchmarkOptions& o = res.options;
  // Canonical names ("cuckoo" -> "csa", "ln_sbplx" -> "LN_SBPLX"), checked before any run.
  for (std::string& a : res.options.algorithms) a = parse_algorithm_spec(a).label;

  const Problem problem(o);
  res.problem_description = problem.description();
  res.dim = problem.dim();
  res.relative_targets = problem.relative_targets();
  res.tolerances = res.relative_targets ? std::vector<double>{1e-1, 1e-2, 1e-3, 1e-4}
                                        : std::vector<double>{1e1, 1e0, 1e-1, 1e-2, 1e-3, 1e-4};

  // Runs, algorithm-major; each result lands at its own index k = algorithm x K + seed - 1.
  const std::size_t A = o.algorithms.size(), K = static_cast<std::size_t>(o.seeds);
  res.runs.resize(A * K);
  if (!o.cache_dir.empty()) std::filesystem::create_directories(o.cache_dir);
  const auto algorithm_of = [&](std::size_t k) -> const std::string& { return o.algorithms[k / K]; };
  const auto seed_of = [&](std::size_t k) { return static_cast<std::uint64_t>(k % K + 1); };
  const auto key_of = [&](std::size_t k) {
    return run_key(o, problem.description(), algorithm_of(k), seed_of(k));
  };
  const auto file_of = [&](std::size_t k) {
    return o.cache_dir.empty() ? std::filesystem::path()
                               : std::filesystem::path(o.cache_dir) /
                                     (file_name_of(algorithm_of(k)) + "-s" + std::to_string(seed_of(k)) + ".json");
  };
  std::mutex progress_mutex;  // on_run is called one call at a time
  const auto finished = [&](std::size_t k) {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    if (o.on_run) o.on_run(res.runs[k]);
  };

  // Read back what the cache holds; the rest is to run. A deterministic method runs seed 1
  // only: its other seeds are copies (below).
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < A * K; ++k) {
    if (seed_of(k) > 1 && is_deterministic(algorithm_of(k))) continue;
    const std::filesystem::path file = file_of(k);
    std::optional<BenchmarkRun> cached = file.empty() ? std::nullopt : cached_run(file, key_of(k));
    if (!cached) {
      todo.push_back(k);
      continue;
    }
    res.runs[k] = std::move(*cached);
    finished(k);
  }
  // Kept at once, so an interruption loses only the runs under way.
  const auto keep = [&](std::size_t k, BenchmarkRun run) {
    res.runs[k] = std::move(run);
    const std::filesystem::path file = file_of(k);
    if (!file.empty()) save_run(file, run_to_json(res.runs[k], key_of(k)));
    finished(k);
  };
  if (o.spread) {
    o.spread(benchmark_task_setup(o, todo), todo.size(), [&](std::size_t i, const std::string& text) {
      keep(todo.at(i), run_from_json(nlohmann::json::parse(text)));
    });
  } else {
    // One failed run does not stop the others: each finished run is kept before the first
    // failure is rethrown.
    ThreadPool(o.threads).for_each_all(todo.size(), [&](std::size_t i) {
      const std::size_t k = todo[i];
      keep(k, run_one(problem, algorithm_of(k), seed_of(k), o.budget));
    });
  }
  for (std::size_t k = 0; k < A * K; ++k)
    if (k % K != 0 && is_deterministic(o.algorithms[k / K])) {
      res.runs[k] = res.runs[k - k % K];
      res.runs[k].seed = k % K + 1;
    }

  res.f_best = kInf;
  for (const BenchmarkRun& r : res.runs) res.f_best = std::min(res.f_best, r.best);
  for (double tol : res.tolerances)
    res.targets.push_back(res.relative_targets ? res.f_best + tol * std::abs(res.f_best) : tol);

  for (std::size_t a = 0; a < A; ++a) {
    AlgorithmSummary s;
    s.algorithm = o.algorithms[a];
    std::vector<double> bests, walls;
    for (std::size_t k = 0; k < K; ++k) {
      const BenchmarkRun& r = res.runs[a * K + k];
      bests.push_back(r.best);
      walls.push_back(r.wall_s);
      if (r.stop_reason == stop_reason_name(StopReason::Failed)) ++s.failed;
    }
    s.median_best = median(bests);
    s.q25_best = quantile(bests, 0.25);
    s.q75_best = quantile(bests, 0.75);
    s.median_wall_s = median(walls);
    for (double t : res.targets) {
      std::vector<double> evals;
      for (std::size_t k = 0; k < K; ++k)
        if (auto e = evaluations_to_reach(res.runs[a * K + k], t)) evals.push_back(static_cast<double>(*e));
      s.reached.push_back(static_cast<int>(evals.size()));
      s.median_evaluations.push_back(evals.empty() ? std::nullopt : std::optional<double>(median(evals)));
    }
    res.summaries.push_back(std::move(s));
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace quadtune
