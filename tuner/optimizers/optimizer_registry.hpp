#pragma once
// Every optimizer quadtune offers, in one table. An entry has its name and aliases, a doc
// line, the [optimizer] keys it reads (from its options schema), a validation, a factory,
// the evaluations it plans for a budget and the phases a run goes through (what
// `tune --dry-run` shows and times). The job reader, `optimize-test`, the optimizer
// benchmark and the tuning run all go through it, so a new optimizer (CMA-ES, `auto`) is its
// own file plus one entry in optimizer_registry.cpp (and its options member below).
//
// Names are matched ignoring ASCII case (the rule of core/enum_table.hpp); the canonical
// name is what runs report. A key of [optimizer] that another entry reads is refused with
// the entry it belongs to, so `pa = 7` under `algorithm = "LN_SBPLX"` is an error.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tuner/optimizers/auto_search.hpp"
#include "tuner/optimizers/cma_es.hpp"
#include "tuner/optimizers/cuckoo_search.hpp"
#include "tuner/optimizers/nlopt_optimizer.hpp"
#include "tuner/optimizers/optimizer.hpp"
#include "tuner/optimizers/stop_criteria.hpp"
#include "tuner/pareto/nsga2.hpp"
#include "tuner/pareto/pareto_optimizer.hpp"

namespace quadtune {

class TableReader;

/// The options of every optimizer; an entry reads and uses its own member.
struct OptimizerOptions {
  std::uint64_t seed = 1;  ///< the run's seed: the result is a function of it alone
  int dim = 0;             ///< the problem's dimension when known (the job reader sets it), for budget checks
  CuckooOptions cuckoo;
  NloptOptions nlopt;
  CmaesOptions cmaes;
  AutoOptions portfolio;  ///< `auto` (job-file keys batch and local_scale; its other rules are fixed)
  Nsga2Options nsga2;
  /// [optimizer] warm_start = "DIR": a finished run whose best point (and front) start this one,
  /// as written (relative to the job file's folder; tuner/jobs/warm_start.hpp). Empty: none.
  std::string warm_start;

  /// Validates every option set (whichever algorithm is chosen).
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// One phase of a run: the algorithm that runs, for how many evaluations, asking for points in
/// batches of `batch` (which bounds the phase's parallelism).
struct OptimizerPhase {
  std::string algorithm;  ///< canonical: "csa", "LN_SBPLX", "cmaes" (auto's second phase)
  long evaluations = 0;   ///< planned; 0 when unknown (a wall-clock budget, or what the phase before leaves)
  long batch = 1;         ///< points per batch: a population, or 1 (NLopt)
};

struct OptimizerEntry {
  std::string name;                  ///< canonical: "csa", "LN_SBPLX"
  std::vector<std::string> aliases;  ///< also accepted: "cuckoo"
  std::string family;                ///< "cuckoo search", "NLopt": names the owner in messages
  std::string doc;                   ///< one line for docs and --help
  std::vector<std::string> keys;     ///< the [optimizer] keys it reads, besides `algorithm`

  /// Reads `keys` from the [optimizer] table into the options (types checked).
  void (*read)(const OptimizerEntry& e, TableReader& r, OptimizerOptions& o) = nullptr;
  /// Its options' first violation: key (for the line) and message.
  std::optional<std::pair<std::string, std::string>> (*check)(const OptimizerOptions& o) = nullptr;
  /// A budget it cannot honour ("below one population"); nullopt when fine.
  std::optional<std::string> (*check_budget)(const OptimizerOptions& o, const StopCriteria& b) = nullptr;
  /// Builds it; throws std::invalid_argument for invalid options. Null for a multi-objective entry.
  std::unique_ptr<Optimizer> (*make)(const OptimizerEntry& e, const OptimizerOptions& o) = nullptr;
  /// Evaluations the run will take under the budget; 0 when unknown (wall clock only).
  long (*planned_evaluations)(const OptimizerOptions& o, const StopCriteria& b) = nullptr;
  /// The phases of a run in dimension `dim` under the budget, in order; one for every entry
  /// but a portfolio (auto: its local phase, then CMA-ES).
  std::vector<OptimizerPhase> (*phases)(const OptimizerEntry& e, const OptimizerOptions& o, int dim,
                                        const StopCriteria& b) = nullptr;
  /// A multi-objective entry (NSGA-II) builds a ParetoOptimizer instead (objective.mode = "pareto").
  std::unique_ptr<ParetoOptimizer> (*make_pareto)(const OptimizerEntry& e, const OptimizerOptions& o) = nullptr;

  [[nodiscard]] bool reads(std::string_view key) const;
  /// Whether it makes a front (objective.mode = "pareto") rather than one best point.
  [[nodiscard]] bool pareto() const { return make_pareto != nullptr; }
};

/// auto, csa, cmaes, then the NLopt algorithms (nlopt_algorithm_names() order).
[[nodiscard]] const std::vector<OptimizerEntry>& optimizer_registry();

/// The entry named `name` or one of its aliases, ignoring ASCII case; null when none.
[[nodiscard]] const OptimizerEntry* find_optimizer(std::string_view name);

/// "csa, cuckoo, GN_DIRECT, ...": every name and alias, for messages.
[[nodiscard]] std::vector<std::string> optimizer_names();

/// Throws std::invalid_argument for an unknown name ("algorithm = foo: expected one of csa,
/// cuckoo, GN_DIRECT, ...") or invalid options (their validate() message).
[[nodiscard]] std::unique_ptr<Optimizer> make_optimizer(const std::string& algorithm,
                                                        const OptimizerOptions& options);

/// The same for a multi-objective entry; throws std::invalid_argument for a name that is not one.
[[nodiscard]] std::unique_ptr<ParetoOptimizer> make_pareto_optimizer(const std::string& algorithm,
                                                                    const OptimizerOptions& options);
/// The canonical names of the multi-objective entries, for messages.
[[nodiscard]] std::vector<std::string> pareto_optimizer_names();

/// The evaluations a run of `algorithm` plans under `budget` (0 = unknown); unknown names give 0.
[[nodiscard]] long planned_evaluations(const std::string& algorithm, const OptimizerOptions& options,
                                       const StopCriteria& budget);

/// The phases a run of `algorithm` in dimension `dim` plans under `budget` (OptimizerEntry::phases);
/// throws std::invalid_argument for an unknown name, as make_optimizer.
[[nodiscard]] std::vector<OptimizerPhase> planned_phases(const std::string& algorithm,
                                                         const OptimizerOptions& options, int dim,
                                                         const StopCriteria& budget);

/// Reads the [optimizer] table: `algorithm` and the chosen entry's keys.
/// A key another entry reads fails as "<file>:<line>:<col>: optimizer.<key>: belongs to
/// <owner>, not <algorithm>"; others are unknown keys. Returns the canonical name.
/// `default_algorithm` when the table has no `algorithm` (a Pareto job's is "nsga2").
std::string read_optimizer_table(TableReader& r, OptimizerOptions& options,
                                 const char* default_algorithm = "auto");

/// An algorithm with some of its [optimizer] keys in one word, as the optimizer benchmark takes
/// it: "cmaes/sigma0=0.05/restarts=none", "auto/batch=8". Each key=value is read as the job
/// file's [optimizer] table reads it (the same checks and messages); a value that is not a
/// number or a boolean is a string. `label` is the canonical name with the keys as given
/// ("auto/batch=8"): runs are named and cached by it.
struct AlgorithmSpec {
  std::string name;   ///< canonical: "auto"
  std::string label;  ///< "auto/batch=8"; the name alone when no key is given
  OptimizerOptions options;
};
/// Throws std::invalid_argument naming the spec and the bad key or value.
[[nodiscard]] AlgorithmSpec parse_algorithm_spec(const std::string& spec);

/// The docs/jobs.md table of [optimizer]: every key, its owner, default, allowed values.
[[nodiscard]] std::string optimizer_markdown();

}  // namespace quadtune
