#include "tuner/optimizers/optimizer_registry.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "core/enum_table.hpp"
#include "core/join.hpp"
#include "core/schema.hpp"
#include "tuner/jobs/job_error.hpp"
#include "tuner/jobs/table_reader.hpp"

namespace quadtune {

namespace {

/// The options with the problem's dimension, which the plans of CMA-ES read.
OptimizerOptions in_dimension(const OptimizerOptions& o, int dim) {
  OptimizerOptions d = o;
  d.dim = dim;
  return d;
}

// ---- cuckoo search ---------------------------------------------------------------------

void read_cuckoo(const OptimizerEntry& e, TableReader& r, OptimizerOptions& o) {
  for (const auto& f : cuckoo_options_schema().fields)
    if (f.in_file && e.reads(f.key)) read_field(r, f, o.cuckoo);
}

std::optional<std::pair<std::string, std::string>> check_cuckoo(const OptimizerOptions& o) {
  if (auto v = cuckoo_options_schema().first_violation(o.cuckoo)) return std::make_pair(v->key, v->message);
  return std::nullopt;
}

std::optional<std::string> cuckoo_budget(const OptimizerOptions& o, const StopCriteria& b) {
  if (b.max_evaluations > 0 && b.max_evaluations < o.cuckoo.nests)
    return "budget.max_evaluations = " + std::to_string(b.max_evaluations) +
           ": below one population of " + std::to_string(o.cuckoo.nests) + " nests";
  return std::nullopt;
}

std::unique_ptr<Optimizer> make_cuckoo(const OptimizerEntry&, const OptimizerOptions& o) {
  return std::make_unique<CuckooSearch>(o.cuckoo, o.seed);
}

/// n + 2 n G after G generations (cuckoo_search.hpp), capped by max_evaluations.
long cuckoo_planned(const OptimizerOptions& o, const StopCriteria& b) {
  long plan = b.max_evaluations;
  if (b.max_generations > 0) {
    const long by_gen = o.cuckoo.nests * (1 + 2 * b.max_generations);
    plan = plan > 0 ? std::min(plan, by_gen) : by_gen;
  }
  return plan;
}

/// One phase: the whole run asks for one population of nests at a time.
std::vector<OptimizerPhase> cuckoo_phases(const OptimizerEntry& e, const OptimizerOptions& o, int,
                                          const StopCriteria& b) {
  return {{e.name, cuckoo_planned(o, b), o.cuckoo.nests}};
}

// ---- CMA-ES ----------------------------------------------------------------------------

void read_cmaes(const OptimizerEntry& e, TableReader& r, OptimizerOptions& o) {
  for (const auto& f : cmaes_options_schema().fields)
    if (f.in_file && e.reads(f.key)) read_field(r, f, o.cmaes);
}

std::optional<std::pair<std::string, std::string>> check_cmaes(const OptimizerOptions& o) {
  if (auto v = cmaes_options_schema().first_violation(o.cmaes)) return std::make_pair(v->key, v->message);
  return std::nullopt;
}

std::optional<std::string> cmaes_budget(const OptimizerOptions& o, const StopCriteria& b) {
  const int lambda = cmaes_first_lambda(o.cmaes, o.dim > 0 ? o.dim : 1);
  if (b.max_evaluations > 0 && b.max_evaluations < lambda)
    return "budget.max_evaluations = " + std::to_string(b.max_evaluations) +
           ": below one CMA-ES generation of lambda = " + std::to_string(lambda) + " points";
  return std::nullopt;
}

std::unique_ptr<Optimizer> make_cmaes(const OptimizerEntry&, const OptimizerOptions& o) {
  return std::make_unique<CmaesSearch>(o.cmaes, o.seed);
}

/// Whole generations: max_evaluations, or unknown (restarts change lambda).
long cmaes_planned(const OptimizerOptions& o, const StopCriteria& b) {
  long plan = b.max_evaluations;
  if (b.max_generations > 0 && o.cmaes.restarts == CmaesRestarts::None) {
    const long by_gen = static_cast<long>(cmaes_first_lambda(o.cmaes, o.dim > 0 ? o.dim : 1)) * b.max_generations;
    plan = plan > 0 ? std::min(plan, by_gen) : by_gen;
  }
  return plan;
}

/// One phase, batches of the first run's lambda (restarts change it later).
std::vector<OptimizerPhase> cmaes_phases(const OptimizerEntry& e, const OptimizerOptions& o, int dim,
                                         const StopCriteria& b) {
  return {{e.name, cmaes_planned(in_dimension(o, dim), b), cmaes_first_lambda(o.cmaes, dim)}};
}

// ---- NSGA-II ---------------------------------------------------------------------------

void read_nsga2(const OptimizerEntry& e, TableReader& r, OptimizerOptions& o) {
  for (const auto& f : nsga2_options_schema().fields)
    if (f.in_file && e.reads(f.key)) read_field(r, f, o.nsga2);
}

std::optional<std::pair<std::string, std::string>> check_nsga2(const OptimizerOptions& o) {
  if (auto v = nsga2_options_schema().first_violation(o.nsga2)) return std::make_pair(v->key, v->message);
  return std::nullopt;
}

std::optional<std::string> nsga2_budget(const OptimizerOptions& o, const StopCriteria& b) {
  const int n = nsga2_population(o.nsga2, o.dim > 0 ? o.dim : 1, b.max_evaluations);
  if (b.max_evaluations > 0 && b.max_evaluations < n)
    return "budget.max_evaluations = " + std::to_string(b.max_evaluations) +
           ": below NSGA-II's initial population of " + std::to_string(n) + " points";
  // The options' own checks, now that the job gives the default population its size.
  Nsga2Options sized = o.nsga2;
  sized.population = n;
  return sized.validate();
}

std::unique_ptr<ParetoOptimizer> make_nsga2(const OptimizerEntry&, const OptimizerOptions& o) {
  return std::make_unique<Nsga2>(o.nsga2, o.seed);
}

/// The initial population N, then whole generations of lambda: the most within max_evaluations,
/// or N + lambda G. Without the dimension the default N is unknown: max_evaluations bounds the plan.
long nsga2_planned(const OptimizerOptions& o, const StopCriteria& b) {
  if (o.dim <= 0 && o.nsga2.population == 0) return b.max_evaluations;
  const long n = nsga2_population(o.nsga2, o.dim > 0 ? o.dim : 1, b.max_evaluations);
  const long lambda = nsga2_offspring(o.nsga2, static_cast<int>(n));
  long plan = b.max_evaluations >= n ? n + ((b.max_evaluations - n) / lambda) * lambda : 0;
  if (b.max_generations > 0) {
    const long by_gen = n + lambda * b.max_generations;
    plan = plan > 0 ? std::min(plan, by_gen) : by_gen;
  }
  return plan;
}

std::vector<OptimizerPhase> nsga2_phases(const OptimizerEntry& e, const OptimizerOptions& o, int dim,
                                         const StopCriteria& b) {
  // The batch of every generation but the first (the population's).
  return {{e.name, nsga2_planned(in_dimension(o, dim), b),
           nsga2_offspring(o.nsga2, nsga2_population(o.nsga2, dim, b.max_evaluations))}};
}

// ---- auto ------------------------------------------------------------------------------

void read_auto(const OptimizerEntry& e, TableReader& r, OptimizerOptions& o) {
  for (const auto& f : auto_options_schema().fields)
    if (f.in_file && e.reads(f.key)) read_field(r, f, o.portfolio);
}

std::optional<std::pair<std::string, std::string>> check_auto(const OptimizerOptions& o) {
  // A fixed rule has no key of its own: the message is the algorithm's.
  if (auto v = auto_options_schema().first_violation(o.portfolio))
    return std::make_pair(v->key.empty() ? std::string("algorithm") : v->key, v->message);
  return std::nullopt;
}

std::unique_ptr<Optimizer> make_auto(const OptimizerEntry&, const OptimizerOptions& o) {
  return std::make_unique<AutoSearch>(o.portfolio, o.seed);
}

/// max_evaluations, or unknown (wall clock only).
long auto_planned(const OptimizerOptions&, const StopCriteria& b) { return b.max_evaluations; }

/// auto_plan's phases with their batches: the local phase's `batch`, the global phase's first
/// CMA-ES population (BIPOP's restarts change it later).
std::vector<OptimizerPhase> auto_phases(const OptimizerEntry&, const OptimizerOptions& o, int dim,
                                        const StopCriteria& b) {
  std::vector<OptimizerPhase> out;
  for (const AutoPhase& p : auto_plan(o.portfolio, dim, b.max_evaluations))
    out.push_back({p.algorithm, p.evaluations, p.batch});
  return out;
}

// ---- NLopt -----------------------------------------------------------------------------

void read_nlopt(const OptimizerEntry& e, TableReader& r, OptimizerOptions& o) {
  for (const auto& f : nlopt_options_schema().fields)
    if (f.in_file && e.reads(f.key)) read_field(r, f, o.nlopt);
}

std::optional<std::pair<std::string, std::string>> check_nlopt(const OptimizerOptions& o) {
  if (auto v = nlopt_options_schema().first_violation(o.nlopt)) return std::make_pair(v->key, v->message);
  return std::nullopt;
}

std::unique_ptr<Optimizer> make_nlopt(const OptimizerEntry& e, const OptimizerOptions& o) {
  return std::make_unique<NloptOptimizer>(e.name, o.nlopt, o.seed);
}

/// NLopt counts evaluations only: max_evaluations (maxeval) or unknown.
long nlopt_planned(const OptimizerOptions&, const StopCriteria& b) { return b.max_evaluations; }

/// One phase, one point at a time (our adapter evaluates NLopt's points as they come).
std::vector<OptimizerPhase> nlopt_phases(const OptimizerEntry& e, const OptimizerOptions& o, int,
                                         const StopCriteria& b) {
  return {{e.name, nlopt_planned(o, b), 1}};
}

struct NloptDoc {
  const char* name;
  const char* doc;
};
constexpr NloptDoc kNloptDocs[] = {
    {"GN_DIRECT", "DIRECT, global, deterministic (Jones et al. 1993)"},
    {"GN_DIRECT_L", "DIRECT-L, locally biased DIRECT (Gablonsky & Kelley 2001)"},
    {"GN_DIRECT_L_RAND", "DIRECT-L with randomized tie-breaking"},
    {"GN_CRS2_LM", "controlled random search with local mutation (Kaelo & Ali 2006)"},
    {"GN_ISRES", "improved stochastic ranking evolution strategy (Runarsson & Yao 2005)"},
    {"GN_ESCH", "evolutionary algorithm (da Silva Santos et al. 2010)"},
    {"GN_MLSL_LDS", "multi-level single-linkage on a low-discrepancy sequence, local_algorithm from each start"},
    {"LN_SBPLX", "Subplex, Nelder-Mead on subspaces (Rowan 1990), from the base gains"},
    {"LN_NELDERMEAD", "Nelder-Mead simplex, from the base gains"},
    {"LN_BOBYQA", "BOBYQA quadratic model (Powell 2009), from the base gains"},
    {"LN_COBYLA", "COBYLA linear approximations (Powell 1994), from the base gains"},
    {"LN_PRAXIS", "principal-axis method (Brent 1972), from the base gains"},
    {"LN_NEWUOA_BOUND", "NEWUOA with bounds (Powell 2004), from the base gains"},
};

std::vector<OptimizerEntry> build_registry() {
  std::vector<OptimizerEntry> v;
  v.push_back({"auto", {}, "auto",
               "a portfolio: implicit filtering from the base gains, a block of 4 gains at a time (8 points at once), then a "
               "small-step CMA-ES from its best (batch = 1: LN_SBPLX, one at a time), then BIPOP-CMA-ES, the "
               "budget split by dimension and size; docs/optimizers.md#auto",
               {"batch", "local_scale", "local_block", "global_start"}, &read_auto, &check_auto, nullptr, &make_auto, &auto_planned,
               &auto_phases});
  v.push_back({"csa", {"cuckoo"}, "cuckoo search",
               "cuckoo search (Yang & Deb 2009), population-parallel; docs/optimizers.md",
               {"nests", "pa", "beta", "alpha"}, &read_cuckoo, &check_cuckoo, &cuckoo_budget,
               &make_cuckoo, &cuckoo_planned, &cuckoo_phases});
  v.push_back({"cmaes", {"cma-es"}, "CMA-ES",
               "CMA-ES with IPOP/BIPOP restarts and mirrored bounds (Hansen 2016), population-parallel; "
               "docs/optimizers.md#cma-es",
               {"sigma0", "lambda", "restarts", "max_restarts", "tol_fun", "tol_x"}, &read_cmaes, &check_cmaes,
               &cmaes_budget, &make_cmaes, &cmaes_planned, &cmaes_phases});
  {
    OptimizerEntry e{"nsga2", {"nsga-ii"}, "NSGA-II",
                     "NSGA-II with Deb's constrained domination (Deb et al. 2002), population-parallel, for "
                     "objective.mode = \"pareto\"; docs/pareto.md",
                     {"population", "crossover_probability", "crossover_eta", "swap_probability",
                      "mutation_probability", "mutation_eta", "offspring", "survival"},
                     &read_nsga2, &check_nsga2, &nsga2_budget, nullptr, &nsga2_planned, &nsga2_phases};
    e.make_pareto = &make_nsga2;
    v.push_back(std::move(e));
  }
  for (const std::string& name : nlopt_algorithm_names()) {
    OptimizerEntry e;
    e.name = name;
    e.family = "NLopt";
    for (const auto& d : kNloptDocs)
      if (name == d.name) e.doc = std::string("NLopt ") + d.doc;
    e.keys = {"xtol_rel", "ftol_rel"};
    if (name == "GN_CRS2_LM" || name == "GN_ISRES" || name == "GN_ESCH" || name == "GN_MLSL_LDS")
      e.keys.push_back("population");
    if (name == "GN_MLSL_LDS") e.keys.push_back("local_algorithm");
    e.read = &read_nlopt;
    e.check = &check_nlopt;
    e.make = &make_nlopt;
    e.planned_evaluations = &nlopt_planned;
    e.phases = &nlopt_phases;
    v.push_back(std::move(e));
  }
  return v;
}

/// Who reads `key`: "csa (cuckoo search)", "the NLopt algorithms", or a list of names.
std::string owners_of(const std::string& key) {
  std::vector<std::string> owners;
  std::vector<std::string> families;
  for (const auto& e : optimizer_registry()) {
    if (!e.reads(key)) continue;
    owners.push_back(e.name);
    if (std::find(families.begin(), families.end(), e.family) == families.end()) families.push_back(e.family);
  }
  if (owners.size() == 1) {
    const OptimizerEntry* e = find_optimizer(owners[0]);
    return owners[0] + " (" + e->family + ")";
  }
  if (families.size() == 1) {
    const long in_family = std::count_if(optimizer_registry().begin(), optimizer_registry().end(),
                                         [&](const OptimizerEntry& e) { return e.family == families[0]; });
    if (in_family == static_cast<long>(owners.size())) return "the " + families[0] + " algorithms";
  }
  return join(owners);
}

}  // namespace

bool OptimizerEntry::reads(std::string_view key) const {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

std::optional<std::string> OptimizerOptions::validate() const {
  if (auto err = cuckoo.validate()) return err;
  if (auto err = cmaes.validate()) return err;
  if (auto err = portfolio.validate()) return err;
  if (auto err = nsga2.validate()) return err;
  return nlopt.validate();
}

const std::vector<OptimizerEntry>& optimizer_registry() {
  static const std::vector<OptimizerEntry> r = build_registry();
  return r;
}

const OptimizerEntry* find_optimizer(std::string_view name) {
  for (const auto& e : optimizer_registry()) {
    if (equal_ignoring_case(name, e.name)) return &e;
    for (const auto& a : e.aliases)
      if (equal_ignoring_case(name, a)) return &e;
  }
  return nullptr;
}

std::vector<std::string> optimizer_names() {
  std::vector<std::string> names;
  for (const auto& e : optimizer_registry()) {
    names.push_back(e.name);
    names.insert(names.end(), e.aliases.begin(), e.aliases.end());
  }
  return names;
}

std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm, const OptimizerOptions& options) {
  const OptimizerEntry* e = find_optimizer(algorithm);
  if (!e) throw std::invalid_argument("algorithm = " + algorithm + ": expected one of " + join(optimizer_names()));
  if (e->pareto())
    throw std::invalid_argument("algorithm = " + algorithm +
                                ": a multi-objective algorithm; it runs in a job with objective.mode = \"pareto\"");
  return e->make(*e, options);
}

std::unique_ptr<ParetoOptimizer> make_pareto_optimizer(const std::string& algorithm, const OptimizerOptions& options) {
  const OptimizerEntry* e = find_optimizer(algorithm);
  if (!e || !e->pareto())
    throw std::invalid_argument("algorithm = " + algorithm + ": not a multi-objective algorithm; expected one of " +
                                join(pareto_optimizer_names()));
  return e->make_pareto(*e, options);
}

std::vector<std::string> pareto_optimizer_names() {
  std::vector<std::string> names;
  for (const auto& e : optimizer_registry())
    if (e.pareto()) names.push_back(e.name);
  return names;
}

long planned_evaluations(const std::string& algorithm, const OptimizerOptions& options,
                         const StopCriteria& budget) {
  const OptimizerEntry* e = find_optimizer(algorithm);
  return e ? e->planned_evaluations(options, budget) : 0;
}

std::vector<OptimizerPhase> planned_phases(const std::string& algorithm, const OptimizerOptions& options,
                                           int dim, const StopCriteria& budget) {
  const OptimizerEntry* e = find_optimizer(algorithm);
  if (!e) throw std::invalid_argument("algorithm = " + algorithm + ": expected one of " + join(optimizer_names()));
  return e->phases(*e, options, dim, budget);
}

std::string read_optimizer_table(TableReader& r, OptimizerOptions& options, const char* default_algorithm) {
  const std::string name = r.string("algorithm").value_or(default_algorithm);
  const OptimizerEntry* e = find_optimizer(name);
  if (!e) {
    std::vector<std::string> canonical;
    for (const auto& x : optimizer_registry()) canonical.push_back(x.name);
    r.fail(r.get("algorithm"), "algorithm",
           "\"" + name + "\" is not offered; expected one of " + join(canonical));
  }
  e->read(*e, r, options);
  // Every algorithm can start from a previous run (its best point; NSGA-II also its front).
  if (auto w = r.string("warm_start")) {
    if (w->empty()) r.fail(r.get("warm_start"), "warm_start", "expected the folder of a finished run");
    options.warm_start = *w;
  }
  for (const std::string& k : r.unasked()) {
    const bool someone = std::any_of(optimizer_registry().begin(), optimizer_registry().end(),
                                     [&](const OptimizerEntry& x) { return x.reads(k); });
    if (someone)
      r.fail(r.peek(k), k, "belongs to " + owners_of(k) + ", not " + e->name +
                               "; remove it or choose an algorithm that reads it");
  }
  r.reject_unknown();
  if (auto v = e->check(options)) r.fail_at(r.peek(v->first), v->second);
  return e->name;
}

AlgorithmSpec parse_algorithm_spec(const std::string& spec) {
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const std::size_t slash = spec.find('/', from);
    parts.push_back(spec.substr(from, slash == std::string::npos ? std::string::npos : slash - from));
    if (slash == std::string::npos) break;
    from = slash + 1;
  }
  const OptimizerEntry* e = find_optimizer(parts.front());
  if (!e) throw std::invalid_argument("algorithm " + spec + ": expected one of " + join(optimizer_names()));
  AlgorithmSpec out;
  out.name = e->name;
  out.label = e->name;
  std::string text = "algorithm = \"" + e->name + "\"\n";
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::size_t eq = parts[i].find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == parts[i].size())
      throw std::invalid_argument("algorithm " + spec + ": \"" + parts[i] + "\": expected key=value");
    const std::string key = parts[i].substr(0, eq), value = parts[i].substr(eq + 1);
    // A number or a boolean as written; anything else is a TOML string.
    char* end = nullptr;
    std::strtod(value.c_str(), &end);
    const bool literal = *end == '\0' || value == "true" || value == "false";
    text += key + " = " + (literal ? value : "\"" + value + "\"") + "\n";
    out.label += "/" + parts[i];
  }
  try {
    const toml::table t = toml::parse(text, std::string_view("algorithm " + spec));
    const std::string origin = "algorithm " + spec;
    TableReader r(t, "optimizer", origin);
    read_optimizer_table(r, out.options);
  } catch (const toml::parse_error& err) {
    throw std::invalid_argument("algorithm " + spec + ": " + std::string(err.description()));
  } catch (const JobError& err) {
    throw std::invalid_argument(err.what());
  }
  return out;
}

std::string optimizer_markdown() {
  std::string out = "| key | type | default | allowed | read by | meaning |\n|---|---|---|---|---|---|\n";
  std::vector<std::string> names;
  for (const auto& e : optimizer_registry()) names.push_back("`" + e.name + "`");
  out += "| `algorithm` | string | `\"auto\"` (`\"nsga2\"` with objective.mode = `\"pareto\"`) | " + join(names) +
         " | | the optimizer (below); names ignore case, `\"cuckoo\"` = `\"csa\"`, `\"cma-es\"` = `\"cmaes\"` |\n";
  out += "| `warm_start` | string | | the folder of a finished run of the same controller and free gains | every "
         "algorithm | start from that run's best point (NSGA-II: also its front); docs/jobs.md#warm-start |\n";
  const OptimizerOptions defaults;
  auto rows = [&](const auto& schema, const auto& values) {
    for (const auto& f : schema.fields) {
      if (!f.in_file) continue;
      std::string type = f.type == schema::Type::Integer                                   ? "integer"
                         : f.type == schema::Type::String || f.type == schema::Type::Enum ? "string"
                                                                                          : "number";
      std::string allowed = f.type == schema::Type::String ? "" : f.constraint.text(f.type == schema::Type::Integer);
      if (f.type == schema::Type::Enum) {
        std::vector<std::string> names;
        for (auto n : std::get<schema::EnumRef<std::decay_t<decltype(values)>>>(f.access).names())
          names.push_back("`\"" + std::string(n) + "\"`");
        allowed = join(names);
      }
      if (f.key == "local_algorithm") {
        std::vector<std::string> loc;
        for (const auto& n : nlopt_local_algorithm_names()) loc.push_back("`" + n + "`");
        allowed = join(loc);
      }
      out += "| `" + std::string(f.key) + "` | " + type + " | `" + f.value_text(values, true) + "` | " +
             allowed + " | " + owners_of(std::string(f.key)) + " | " + std::string(f.doc) + " |\n";
    }
  };
  rows(cuckoo_options_schema(), defaults.cuckoo);
  rows(cmaes_options_schema(), defaults.cmaes);
  rows(nlopt_options_schema(), defaults.nlopt);
  rows(nsga2_options_schema(), defaults.nsga2);
  rows(auto_options_schema(), defaults.portfolio);
  out += "\n| algorithm | meaning |\n|---|---|\n";
  for (const auto& e : optimizer_registry()) out += "| `" + e.name + "` | " + e.doc + " |\n";
  return out;
}

}  // namespace quadtune
