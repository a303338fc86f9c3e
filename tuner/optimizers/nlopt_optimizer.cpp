#include "tuner/optimizers/nlopt_optimizer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <sstream>
#include <stdexcept>

#include <nlopt.hpp>

#include "core/join.hpp"
#include "core/schema.hpp"

namespace quadtune {

namespace {

struct AlgorithmEntry {
  const char* name;
  nlopt::algorithm id;
};

constexpr AlgorithmEntry kAlgorithms[] = {
    {"GN_DIRECT", nlopt::GN_DIRECT},
    {"GN_DIRECT_L", nlopt::GN_DIRECT_L},
    {"GN_DIRECT_L_RAND", nlopt::GN_DIRECT_L_RAND},
    {"GN_CRS2_LM", nlopt::GN_CRS2_LM},
    {"GN_ISRES", nlopt::GN_ISRES},
    {"GN_ESCH", nlopt::GN_ESCH},
    {"GN_MLSL_LDS", nlopt::GN_MLSL_LDS},
    {"LN_SBPLX", nlopt::LN_SBPLX},
    {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD},
    {"LN_BOBYQA", nlopt::LN_BOBYQA},
    {"LN_COBYLA", nlopt::LN_COBYLA},
    {"LN_PRAXIS", nlopt::LN_PRAXIS},
    {"LN_NEWUOA_BOUND", nlopt::LN_NEWUOA_BOUND},
};

std::string upper_case(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

const AlgorithmEntry* find_algorithm(const std::string& name) {
  const std::string up = upper_case(name);
  for (const auto& a : kAlgorithms)
    if (up == a.name) return &a;
  return nullptr;
}

bool is_local(const std::string& canonical) { return canonical.rfind("LN_", 0) == 0; }

/// One minimize() call: the state the NLopt callback needs. NLopt sees it only as the
/// `void*` of the trampoline below.
class NloptRun {
 public:
  NloptRun(const BatchObjective& objective, int dim, const StopCriteria& stop,
           const RunHooks& hooks, int record_every, nlopt::opt& opt)
      : objective_(objective), dim_(dim), stop_(stop), record_every_(record_every), opt_(opt),
        monitor_(stop, hooks), points_(1, Eigen::VectorXd::Zero(dim)) {
    result_.best_cost = std::numeric_limits<double>::infinity();
  }

  /// Never throws: an exception must not unwind through NLopt's C code.
  double evaluate(const double* x) noexcept {
    if (forced_) {
      opt_.force_stop();
      return non_finite_stand_in();
    }
    if (stop_.max_evaluations > 0 && result_.evaluations >= stop_.max_evaluations) {
      force(StopReason::MaxEvaluations);
      return non_finite_stand_in();
    }
    try {
      stage_ = "the objective";
      for (int j = 0; j < dim_; ++j) points_[0][j] = x[j];
      costs_.assign(1, std::numeric_limits<double>::infinity());
      objective_(points_, costs_);
      if (costs_.size() != 1) {
        throw std::runtime_error("returned " + std::to_string(costs_.size()) +
                                 " costs for 1 point");
      }
      double c = costs_[0];
      if (std::isnan(c)) c = std::numeric_limits<double>::infinity();
      ++result_.evaluations;
      if (c < result_.best_cost || result_.best_unit.size() == 0) {
        result_.best_cost = c;
        result_.best_unit = points_[0];
      }
      if (std::isfinite(c)) largest_finite_ = std::max(largest_finite_, std::abs(c));
      group_.push_back(c);
      const bool group_end = static_cast<int>(group_.size()) == record_every_;
      if (group_end) {
        ++result_.generations;
        flush_group(result_.generations);
      }
      stage_ = "the should_stop hook";
      if (auto r = monitor_.check(result_, group_end, 1)) force(*r);
      return std::isfinite(c) ? c : non_finite_stand_in();
    } catch (const std::exception& e) {
      fail(e.what());
    } catch (...) {
      fail("a non-standard exception");
    }
    return non_finite_stand_in();
  }

  /// Records the last, partial group once NLopt has returned.
  void finish() {
    try {
      if (!group_.empty()) flush_group(result_.generations + 1);
    } catch (const std::exception& e) {
      fail(e.what());
    }
    result_.elapsed_s = monitor_.elapsed_s();
  }

  [[nodiscard]] const std::optional<StopReason>& forced() const { return forced_; }
  OptimizerResult& result() { return result_; }

 private:
  /// What NLopt sees for an infinite (or NaN) cost: finite and above every cost seen so far.
  /// HUGE_VAL itself sends LN_NEWUOA_BOUND into an endless loop that never calls back.
  [[nodiscard]] double non_finite_stand_in() const { return std::max(1e30, 2.0 * largest_finite_); }

  void flush_group(long generation) {
    stage_ = "the on_batch hook";
    std::vector<double> group;
    group.swap(group_);
    monitor_.record(result_, generation, group);
  }
  void force(StopReason r) {
    forced_ = r;
    opt_.force_stop();
  }
  void fail(const std::string& what) {
    result_.message = stage_ + " threw after " + std::to_string(result_.evaluations) +
                      " evaluations: " + what;
    force(StopReason::Failed);
  }

  const BatchObjective& objective_;
  int dim_;
  const StopCriteria& stop_;
  int record_every_;
  nlopt::opt& opt_;
  RunMonitor monitor_;
  OptimizerResult result_;
  std::vector<Eigen::VectorXd> points_;
  std::vector<double> costs_;
  std::vector<double> group_;
  std::optional<StopReason> forced_;
  std::string stage_ = "the objective";
  double largest_finite_ = 0.0;
};

double nlopt_trampoline(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  return static_cast<NloptRun*>(data)->evaluate(x);
}

const char* nlopt_result_text(nlopt::result code) {
  switch (code) {
    case nlopt::SUCCESS: return "NLopt: success";
    case nlopt::STOPVAL_REACHED: return "NLopt: stopval reached";
    case nlopt::FTOL_REACHED: return "NLopt: ftol_rel reached";
    case nlopt::XTOL_REACHED: return "NLopt: xtol_rel reached";
    case nlopt::MAXEVAL_REACHED: return "NLopt: maxeval reached";
    case nlopt::MAXTIME_REACHED: return "NLopt: maxtime reached";
    default: return "NLopt: unexpected result code";
  }
}

StopReason reason_of(nlopt::result code) {
  switch (code) {
    case nlopt::STOPVAL_REACHED: return StopReason::TargetReached;
    case nlopt::MAXEVAL_REACHED: return StopReason::MaxEvaluations;
    case nlopt::MAXTIME_REACHED: return StopReason::WallClock;
    case nlopt::SUCCESS:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return StopReason::Converged;
    default: return StopReason::Failed;
  }
}

}  // namespace

const std::vector<std::string>& nlopt_algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& a : kAlgorithms) v.emplace_back(a.name);
    return v;
  }();
  return names;
}

const std::vector<std::string>& nlopt_local_algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& a : kAlgorithms)
      if (is_local(a.name)) v.emplace_back(a.name);
    return v;
  }();
  return names;
}

const schema::Schema<NloptOptions>& nlopt_options_schema() {
  using namespace schema;
  using O = NloptOptions;
  static const Schema<O> s = [] {
    Schema<O> sc{
        "optimizer",
        {
            text("local_algorithm", &O::local_algorithm, "MLSL's local method: an LN_ name"),
            integer("population", &O::population, at_least(0, "(0 = NLopt's default)"),
                    "population of CRS2, ISRES, ESCH and MLSL"),
            number("xtol_rel", &O::xtol_rel, non_negative("(0 = off)"), "",
                   "NLopt's relative x tolerance"),
            number("ftol_rel", &O::ftol_rel, non_negative("(0 = off)"), "",
                   "NLopt's relative f tolerance"),
            integer("record_every", &O::record_every, at_least(1),
                    "evaluations per history record"),
        },
        [](const O& o, const Schema<O>& sc) -> std::optional<Violation> {
          const AlgorithmEntry* local = find_algorithm(o.local_algorithm);
          if (local == nullptr || !is_local(local->name))
            return Violation{"local_algorithm", sc.path("local_algorithm") + " = " + o.local_algorithm +
                                                    ": expected one of " +
                                                    join(nlopt_local_algorithm_names())};
          return std::nullopt;
        }};
    sc.fields.back().in_file = false;
    return sc;
  }();
  return s;
}

std::optional<std::string> NloptOptions::validate() const { return nlopt_options_schema().validate(*this); }

NloptOptimizer::NloptOptimizer(const std::string& algorithm, NloptOptions options,
                               std::uint64_t seed)
    : options_(std::move(options)), seed_(seed) {
  const AlgorithmEntry* a = find_algorithm(algorithm);
  if (a == nullptr) {
    throw std::invalid_argument("nlopt algorithm = " + algorithm + ": expected one of " +
                                join(nlopt_algorithm_names()));
  }
  algorithm_ = a->name;
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
}

OptimizerResult NloptOptimizer::minimize(const BatchObjective& objective, int dim,
                                         const std::optional<Eigen::VectorXd>& x0_unit,
                                         const StopCriteria& stop, const RunHooks& hooks) {
  check_minimize_arguments(dim, x0_unit, stop);
  const auto udim = static_cast<unsigned>(dim);
  nlopt::opt opt(find_algorithm(algorithm_)->id, udim);
  NloptRun run(objective, dim, stop, hooks, options_.record_every, opt);

  std::optional<StopReason> reason;
  std::string message;
  try {
    opt.set_lower_bounds(std::vector<double>(udim, 0.0));
    opt.set_upper_bounds(std::vector<double>(udim, 1.0));
    opt.set_min_objective(nlopt_trampoline, &run);
    if (stop.max_evaluations > 0) opt.set_maxeval(static_cast<int>(std::min<long>(stop.max_evaluations, 2147483647L)));
    // NLopt's own time test also runs inside its iterations, between our callbacks.
    if (stop.wall_seconds > 0.0) opt.set_maxtime(stop.wall_seconds);
    if (options_.xtol_rel > 0.0) opt.set_xtol_rel(options_.xtol_rel);
    if (options_.ftol_rel > 0.0) opt.set_ftol_rel(options_.ftol_rel);
    if (options_.population > 0) opt.set_population(static_cast<unsigned>(options_.population));
    if (algorithm_ == "GN_MLSL_LDS") {
      // Each local search needs its own end, or it would spend the whole budget at once.
      nlopt::opt local(find_algorithm(options_.local_algorithm)->id, udim);
      local.set_xtol_rel(options_.xtol_rel > 0.0 ? options_.xtol_rel : 1e-4);
      local.set_ftol_rel(options_.ftol_rel > 0.0 ? options_.ftol_rel : 1e-8);
      opt.set_local_optimizer(local);
    }
    std::vector<double> x(udim, 0.5);
    if (x0_unit && is_local(algorithm_))
      for (unsigned j = 0; j < udim; ++j) x[j] = (*x0_unit)[static_cast<Eigen::Index>(j)];
    nlopt::srand(static_cast<unsigned long>(seed_));
    double f = 0.0;
    const nlopt::result code = opt.optimize(x, f);
    reason = reason_of(code);
    message = nlopt_result_text(code);
  } catch (const nlopt::forced_stop&) {
    reason = StopReason::Interrupted;  // replaced by the reason the callback recorded
  } catch (const nlopt::roundoff_limited&) {
    reason = StopReason::Converged;
    message = "NLopt: roundoff-limited";
  } catch (const std::invalid_argument& e) {
    reason = StopReason::Failed;
    message = std::string("NLopt rejected the set-up: ") + e.what();
  } catch (const std::bad_alloc&) {
    reason = StopReason::Failed;
    message = "NLopt: out of memory";
  } catch (const std::exception& e) {
    reason = StopReason::Failed;
    message = std::string("NLopt failed: ") + e.what();
  }
  run.finish();
  OptimizerResult result = std::move(run.result());
  if (run.forced()) {
    result.reason = *run.forced();  // our own rule (or a failure) decided, whatever NLopt says
  } else {
    result.reason = *reason;
    if (result.message.empty()) result.message = message;
  }
  if (result.reason == StopReason::Failed && result.message.empty()) result.message = message;
  return result;
}

}  // namespace quadtune
