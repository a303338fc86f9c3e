#include "tuner/optimizers/auto_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "core/join.hpp"
#include "core/schema.hpp"
#include "tuner/optimizers/cma_es.hpp"
#include "tuner/optimizers/implicit_filtering.hpp"
#include "tuner/optimizers/nlopt_optimizer.hpp"

namespace quadtune {

namespace {

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool is_local_nlopt(const std::string& name) {
  const auto& names = nlopt_local_algorithm_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// Reasons after which the next phase still runs: the phase, not the run, is over.
bool phase_only(StopReason r) {
  return r == StopReason::MaxEvaluations || r == StopReason::Converged || r == StopReason::Stagnation;
}

}  // namespace

const EnumTable<AutoGlobalStart>& auto_global_start_table() {
  static const EnumTable<AutoGlobalStart> t({
      {AutoGlobalStart::Best, "best", "the global phase from the best point so far, step 0.1"},
      {AutoGlobalStart::Base, "base",
       "the global phase from the base gains with CMA-ES's own step, after a polish that ends when it stalls"},
  });
  return t;
}

const schema::Schema<AutoOptions>& auto_options_schema() {
  using namespace schema;
  using O = AutoOptions;
  static const Schema<O> s{
      "optimizer",
      {
          integer("batch", &O::batch,
                  at_least(-1, "(-1 = by the cases per evaluation; 0 = a whole stencil at once; 1 = Subplex)"),
                  "auto: the local phase's batches: 0 implicit filtering, a stencil (2 local_block points) at once; N >= 2 "
                  "the same, N points at a time (same result); 1 LN_SBPLX, one point at a time; -1: 1 when an "
                  "evaluation has 8 cases or more (they fill the SIMD lanes), else 0"),
          number("local_scale", &O::local_scale, in_range({0.0, false}, {0.5, true}), "",
                 "auto: implicit filtering's first stencil scale, in unit-cube coordinates"),
          integer("local_block", &O::local_block, non_negative("(0 = all of them in one stencil)"),
                  "auto: implicit filtering's coordinates per stencil, taken in turn"),
          enumeration("global_start", &O::global_start, &auto_global_start_table,
                      "auto: where the global phase (BIPOP-CMA-ES) begins: best (the best point so far) or base "
                      "(the base gains, a second search; the polish ends when it stalls)"),
      },
      // The fixed rules, no job-file keys of their own: checked after the keys.
      [](const O& o, const Schema<O>&) -> std::optional<Violation> {
        auto broken = [](std::string message) { return Violation{"", std::move(message)}; };
        if (!is_local_nlopt(o.local_algorithm))
          return broken("auto.local_algorithm = " + o.local_algorithm + ": expected one of " +
                        join(nlopt_local_algorithm_names()));
        if (o.local_per_dim < 1)
          return broken("auto.local_per_dim = " + std::to_string(o.local_per_dim) + ": must be at least 1");
        if (!(o.local_share > 0.0 && o.local_share <= 1.0))
          return broken("auto.local_share = " + std::to_string(o.local_share) + ": must be in (0, 1]");
        if (!(o.local_xtol_rel >= 0.0 && o.local_xtol_rel < 1.0))
          return broken("auto.local_xtol_rel = " + std::to_string(o.local_xtol_rel) + ": must be in [0, 1)");
        if (!(o.refine_sigma > 0.0 && o.refine_sigma <= 1.0))
          return broken("auto.refine_sigma = " + std::to_string(o.refine_sigma) + ": must be in (0, 1]");
        if (!(o.polish_sigma > 0.0 && o.polish_sigma <= 1.0))
          return broken("auto.polish_sigma = " + std::to_string(o.polish_sigma) + ": must be in (0, 1]");
        if (o.polish_lambda < kCmaesMinLambda)
          return broken("auto.polish_lambda = " + std::to_string(o.polish_lambda) + ": must be at least " +
                        std::to_string(kCmaesMinLambda));
        return std::nullopt;
      }};
  return s;
}

std::optional<std::string> AutoOptions::validate() const { return auto_options_schema().validate(*this); }

AutoOptions resolve_auto_batch(AutoOptions o, std::size_t cases_per_evaluation) {
  if (o.batch == kAutoBatchByCases) o.batch = cases_per_evaluation >= kAutoFullLaneCases ? 1 : 0;
  return o;
}

std::vector<AutoPhase> auto_plan(const AutoOptions& o, int dim, long budget) {
  const long global_batch = cmaes_default_lambda(dim);
  const bool from_base = o.global_start == AutoGlobalStart::Base;
  const double global_sigma = from_base ? CmaesOptions{}.sigma0 : o.refine_sigma;
  const long stall = from_base ? kAutoPolishStallGenerations : 0;
  // The global phase of either plan (the batched plan shows it at 0: it runs on what a converged
  // polish leaves).
  AutoPhase global{"cmaes", 0, global_batch, false, global_sigma, true, from_base};
  const long floor_local = static_cast<long>(o.local_per_dim) * (dim + 1);
  if (o.batch == 1) {
    const std::string& local_name = o.local_algorithm;
    if (budget <= 0) return {{local_name, floor_local, 1, true}, global};
    const long share = static_cast<long>(std::floor(o.local_share * static_cast<double>(budget)));
    long local = std::min(budget, std::max(floor_local, share));
    // A rest below one CMA-ES generation would be lost: the local phase takes it.
    if (budget - local < global_batch) local = budget;
    // Phase 2 is planned even at 0: it gets what phase 1 leaves when it converges early.
    global.evaluations = budget - local;
    return {{local_name, local, 1, true}, global};
  }
  // Batched: implicit filtering for its first local_per_dim (n + 1) evaluations, where it
  // is the fastest of the batched methods, then the small-step CMA-ES, which from there
  // overtakes it (bench/results/auto-batch/), then BIPOP with what a converged polish leaves.
  const long stencil = 2L * (o.local_block > 0 ? std::min(o.local_block, dim) : dim);
  const long local_batch = o.batch <= 0 ? stencil : std::min<long>(o.batch, stencil);
  const long polish_batch = o.polish_lambda;
  AutoPhase polish{"cmaes", 0, polish_batch, false, o.polish_sigma, false, false, stall};
  if (budget <= 0) return {{"implicit-filtering", floor_local, local_batch, true}, polish, global};
  long local = std::min(budget, floor_local);
  if (budget - local < polish_batch) local = budget;
  polish.evaluations = budget - local;
  return {{"implicit-filtering", local, local_batch, true}, polish, global};
}

AutoSearch::AutoSearch(AutoOptions options, std::uint64_t seed) : options_(std::move(options)), seed_(seed) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
}

OptimizerResult AutoSearch::minimize(const BatchObjective& objective, int dim,
                                     const std::optional<Eigen::VectorXd>& x0_unit, const StopCriteria& stop,
                                     const RunHooks& hooks) {
  check_minimize_arguments(dim, x0_unit, stop);
  const double start = steady_seconds();
  phases_run_.clear();

  OptimizerResult total;
  total.best_cost = std::numeric_limits<double>::infinity();
  total.reason = StopReason::MaxEvaluations;
  std::vector<std::string> notes;

  const std::vector<AutoPhase> plan = auto_plan(options_, dim, stop.max_evaluations);
  for (std::size_t p = 0; p < plan.size(); ++p) {
    const AutoPhase& phase = plan[p];
    StopCriteria s = stop;
    // Generations continue from phase to phase (a local "generation" is a record of its
    // evaluations), so the budget's count is of the whole run.
    if (stop.max_generations > 0) {
      s.max_generations = stop.max_generations - total.generations;
      if (s.max_generations <= 0) {
        total.reason = StopReason::MaxGenerations;
        break;
      }
    }
    if (stop.max_evaluations > 0) {
      // Only phase 1 is held to its plan; each later phase may use all that is left (phase 1
      // may have converged early, and the polish may itself converge and leave the rest).
      s.max_evaluations = p > 0 ? stop.max_evaluations - total.evaluations
                                : std::min(phase.evaluations, stop.max_evaluations - total.evaluations);
    } else {
      s.max_evaluations = phase.evaluations;
    }
    if (stop.wall_seconds > 0.0) {
      const double left = stop.wall_seconds - (steady_seconds() - start);
      if (left <= 0.0) {
        total.reason = StopReason::WallClock;
        break;
      }
      s.wall_seconds = left;
    }
    // The polish's stall rule (global_start = "base"), unless the job has a stagnation rule of its own.
    if (phase.stall_generations > 0 && s.stagnation_generations == 0) {
      s.stagnation_generations = phase.stall_generations;
      s.stagnation_tolerance = kAutoPolishStallTolerance;
    }
    std::unique_ptr<Optimizer> opt;
    if (phase.algorithm == "cmaes") {
      CmaesOptions c;
      c.sigma0 = phase.sigma0;
      c.restarts = phase.restarts ? CmaesRestarts::Bipop : CmaesRestarts::None;
      if (!phase.restarts) c.lambda = static_cast<int>(phase.batch);
      // Less than one generation left (a local phase that used the whole budget leaves 0).
      if (stop.max_evaluations > 0 && s.max_evaluations < cmaes_first_lambda(c, dim)) break;
      opt = std::make_unique<CmaesSearch>(c, seed_);
    } else if (phase.algorithm == "implicit-filtering") {
      ImplicitFilteringOptions f;
      f.scale = options_.local_scale;
      f.block = options_.local_block;
      f.batch = std::max(options_.batch, 0);
      opt = std::make_unique<ImplicitFiltering>(f);
    } else {
      NloptOptions n;
      n.xtol_rel = options_.local_xtol_rel;
      opt = std::make_unique<NloptOptimizer>(phase.algorithm, n, seed_);
    }
    if (s.max_evaluations == 0 && s.wall_seconds == 0.0 && s.max_generations == 0) break;  // nothing would end it

    const long eval_offset = total.evaluations;
    const long gen_offset = total.generations;
    RunHooks h;
    h.should_stop = hooks.should_stop;
    h.on_batch = [&](const BatchRecord& rec, const OptimizerResult& so_far) {
      BatchRecord r = rec;
      r.generation += gen_offset;
      r.evaluations += eval_offset;
      if (so_far.best_cost < total.best_cost) {
        total.best_cost = so_far.best_cost;
        total.best_unit = so_far.best_unit;
      }
      r.best = total.best_cost;
      r.elapsed_s = steady_seconds() - start;
      total.evaluations = r.evaluations;
      total.generations = gen_offset + so_far.generations;
      total.elapsed_s = r.elapsed_s;
      total.history.push_back(r);
      if (hooks.on_batch) hooks.on_batch(r, total);
    };
    const std::optional<Eigen::VectorXd> from = !phase.from_start && total.best_unit.size() == dim
                                                    ? std::optional<Eigen::VectorXd>(total.best_unit)
                                                    : x0_unit;
    const OptimizerResult r = opt->minimize(objective, dim, from, s, h);

    total.evaluations = eval_offset + r.evaluations;
    total.generations = gen_offset + r.generations;
    if (r.best_cost < total.best_cost) {
      total.best_cost = r.best_cost;
      total.best_unit = r.best_unit;
    }
    total.reason = r.reason;
    AutoPhase ran = phase;
    ran.evaluations = r.evaluations;
    phases_run_.push_back(ran);
    notes.push_back(phase.algorithm + ": " + std::to_string(r.evaluations) + " evaluations (" +
                    stop_reason_name(r.reason) + (r.message.empty() ? "" : ": " + r.message) + ")");
    if (!phase_only(r.reason)) break;
  }
  total.elapsed_s = steady_seconds() - start;
  total.message = "auto: " + join(notes, "; ");
  return total;
}

}  // namespace quadtune
