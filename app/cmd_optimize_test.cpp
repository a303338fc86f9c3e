// `quadtune optimize-test`: runs one optimizer on a benchmark function and prints one JSON
// object, to check and compare the optimizers apart from any quadrotor.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "app/flag_errors.hpp"
#include "core/schema.hpp"
#include "core/join.hpp"
#include "tuner/evaluation/batch_evaluator.hpp"
#include "tuner/optimizers/cuckoo_search.hpp"
#include "tuner/jobs/job_error.hpp"
#include "tuner/jobs/table_reader.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/benchmark/test_functions.hpp"

namespace quadtune::app {
namespace {

struct OptimizeTestArgs {
  std::string function = "sphere";
  int dim = 2;
  std::string algorithm = "csa";
  long evals = 3000;
  std::uint64_t seed = 1;
  int nests = CuckooOptions{}.nests;
  double pa = CuckooOptions{}.pa;
  int threads = 1;
  double shift = 0.0;
  double target = 0.0;
  bool has_target = false;
  std::vector<std::string> options;  ///< --option KEY=VALUE: [optimizer] keys (docs/jobs.md)
};

/// The --option pairs as an [optimizer] table: `KEY = VALUE` in TOML, a bare word quoted.
std::string options_toml(const OptimizeTestArgs& a) {
  std::string text = "algorithm = \"" + a.algorithm + "\"\n";
  for (const std::string& kv : a.options) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--option " + kv + ": expected KEY=VALUE, e.g. --option restarts=ipop");
    const std::string key = kv.substr(0, eq);
    const std::string value = kv.substr(eq + 1);
    const std::string line = key + " = " + value + "\n";
    try {
      (void)toml::parse(line);
      text += line;
    } catch (const toml::parse_error&) {
      text += key + " = \"" + value + "\"\n";
    }
  }
  return text;
}

double finite_for_json(double v) { return std::isfinite(v) ? v : (v > 0 ? 1e308 : -1e308); }

int run_optimize_test(const OptimizeTestArgs& a) {
  const auto& fnames = test_function_names();
  if (std::find(fnames.begin(), fnames.end(), a.function) == fnames.end())
    throw UsageError("--function = " + a.function + ": expected one of " + join(fnames));
  if (a.dim < 1) throw UsageError("--dim = " + std::to_string(a.dim) + ": must be at least 1");
  if (a.function == "rosenbrock" && a.dim < 2)
    throw UsageError("--dim = " + std::to_string(a.dim) + ": rosenbrock needs at least 2");
  if (a.evals < 1) throw UsageError("--evals = " + std::to_string(a.evals) + ": must be at least 1");
  if (a.threads < 0) throw UsageError("--threads = " + std::to_string(a.threads) + ": must be >= 0 (0 = all cores)");
  if (!(std::abs(a.shift) <= 1.0)) throw UsageError("--shift = " + std::to_string(a.shift) + ": must be in [-1, 1]");

  OptimizerOptions options;
  options.seed = a.seed;
  options.dim = a.dim;
  options.cuckoo.nests = a.nests;
  options.cuckoo.pa = a.pa;
  // The cuckoo options are [optimizer] keys; here the flags set them, and messages say so.
  if (auto v = cuckoo_options_schema().first_violation(options.cuckoo))
    throw UsageError(flag_message(*v, {{"nests", "--nests"}, {"pa", "--pa"}}));
  if (!a.options.empty()) {
    try {
      const toml::table t = toml::parse(options_toml(a));
      TableReader r(t, "optimizer", "--option");
      (void)read_optimizer_table(r, options);
    } catch (const toml::parse_error& e) {
      throw UsageError(std::string("--option: ") + std::string(e.description()));
    } catch (const JobError& e) {
      throw UsageError(e.what());
    }
  }
  if (auto err = options.validate()) throw UsageError(*err);
  std::unique_ptr<Optimizer> optimizer;
  try {
    optimizer = make_optimizer(a.algorithm, options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--") + e.what());
  }
  if (optimizer->name() == "csa" && a.evals < a.nests) {
    throw UsageError("--evals = " + std::to_string(a.evals) + ": cuckoo search needs at least one population (" +
                     std::to_string(a.nests) + " nests)");
  }
  if (optimizer->name() == "cmaes" && a.evals < cmaes_first_lambda(options.cmaes, a.dim)) {
    throw UsageError("--evals = " + std::to_string(a.evals) + ": CMA-ES needs at least one generation (lambda = " +
                     std::to_string(cmaes_first_lambda(options.cmaes, a.dim)) + " points)");
  }

  // --shift moves the minimiser by that fraction of the half-width in every coordinate.
  TestFunction f = make_test_function(a.function, a.dim);
  f.shift = Eigen::VectorXd::Constant(a.dim, a.shift * 0.5 * (f.upper - f.lower));

  BatchEvaluator evaluator([&f](const Eigen::VectorXd& u) { return f(u); },
                           BatchEvaluatorOptions{a.threads, 1e12});
  StopCriteria stop;
  stop.max_evaluations = a.evals;
  if (a.has_target) stop.target_cost = a.target;
  const OptimizerResult r = optimizer->minimize(evaluator.objective(), a.dim, std::nullopt, stop, {});

  nlohmann::json out;
  out["algorithm"] = optimizer->name();
  out["function"] = f.name;
  out["dim"] = a.dim;
  out["seed"] = a.seed;
  out["evals"] = r.evaluations;
  out["max_evals"] = a.evals;
  out["generations"] = r.generations;
  out["best_f"] = finite_for_json(r.best_cost);
  const Eigen::VectorXd x = r.best_unit.size() ? f.to_domain(r.best_unit) : Eigen::VectorXd();
  out["best_x"] = std::vector<double>(x.data(), x.data() + x.size());
  out["wall_s"] = r.elapsed_s;
  out["stop_reason"] = stop_reason_name(r.reason);
  out["stop_sentence"] = stop_reason_sentence(r, stop);
  out["threads"] = a.threads;
  out["shift"] = a.shift;
  if (optimizer->name() == "csa") {
    out["nests"] = a.nests;
    out["pa"] = a.pa;
  }
  if (optimizer->name() == "cmaes") {
    out["lambda"] = cmaes_first_lambda(options.cmaes, a.dim);
    out["sigma0"] = options.cmaes.sigma0;
    out["restarts"] = std::string(cmaes_restarts_table().name(options.cmaes.restarts));
    out["runs"] = static_cast<const CmaesSearch&>(*optimizer).runs().size();
  }
  std::cout << out.dump() << std::endl;
  return r.reason == StopReason::Failed ? 1 : 0;
}

const CommandRegistrar register_optimize_test(80, [](Command& root, int& exit_code) {
  auto args = std::make_shared<OptimizeTestArgs>();
  Command* sub = root.add_subcommand(
      "optimize-test", "Run an optimizer on a benchmark function (" + join(test_function_names()) +
                       ") and print one JSON object");
  sub->add_option("--function", args->function, "benchmark function: " + join(test_function_names()))
      ->capture_default_str();
  sub->add_option("--dim", args->dim, "dimension")->capture_default_str();
  sub->add_option("--algorithm", args->algorithm, "csa, cmaes or an NLopt name: " + join(nlopt_algorithm_names()))
      ->capture_default_str();
  sub->add_option("--evals", args->evals, "evaluation budget")->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
  sub->add_option("--nests", args->nests, "cuckoo search: number of nests")->capture_default_str();
  sub->add_option("--pa", args->pa, "cuckoo search: discovery probability")->capture_default_str();
  sub->add_option("--threads", args->threads, "evaluation threads (0 = all cores)")->capture_default_str();
  sub->add_option("--shift", args->shift,
                  "move the minimiser by this fraction of the half-width in every coordinate")
      ->capture_default_str();
  sub->add_option("--option", args->options,
                  "an [optimizer] key of the algorithm, KEY=VALUE (docs/jobs.md), e.g. "
                  "--option restarts=none --option lambda=20; repeatable");
  Option* target =
      sub->add_option("--target", args->target, "stop once the best cost is at or below this");
  sub->callback([args, target, &exit_code] {
    args->has_target = target->count() > 0;
    exit_code = run_optimize_test(*args);
  });
});

}  // namespace
}  // namespace quadtune::app
