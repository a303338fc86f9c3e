#include "tuner/optimizers/cma_es.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "core/rng.hpp"
#include "core/schema.hpp"

namespace quadtune {

const EnumTable<CmaesRestarts>& cmaes_restarts_table() {
  static const EnumTable<CmaesRestarts> t({
      {CmaesRestarts::None, "none", "one run; it ends at its termination criteria"},
      {CmaesRestarts::Ipop, "ipop", "restart with the population doubled (Auger & Hansen 2005)"},
      {CmaesRestarts::Bipop, "bipop", "alternate large and small populations (Hansen 2009)"},
  });
  return t;
}

const schema::Schema<CmaesOptions>& cmaes_options_schema() {
  using namespace schema;
  using O = CmaesOptions;
  static const Schema<O> s{
      "optimizer",
      {
          number("sigma0", &O::sigma0, in_range({0.0, false}, {1.0, true}), "",
                 "CMA-ES initial step size, in unit-cube coordinates (the box is [0, 1] per gain)"),
          integer("lambda", &O::lambda, at_least(0, "(0 = 4 + floor(3 ln n); else at least 4)"),
                  "CMA-ES population of the first run"),
          enumeration("restarts", &O::restarts, &cmaes_restarts_table,
                      "CMA-ES restart scheme: none, ipop or bipop"),
          integer("max_restarts", &O::max_restarts, at_least(0),
                  "CMA-ES restarts after the first run (BIPOP: the large-population ones)"),
          number("tol_fun", &O::tol_fun, non_negative("(0 = off)"), "",
                 "CMA-ES run ends when its recent costs lie within this"),
          number("tol_x", &O::tol_x, non_negative("(0 = off)"), "",
                 "CMA-ES run ends when its steps are below this (unit cube)"),
      },
      [](const O& o, const Schema<O>& sc) -> std::optional<Violation> {
        if (o.lambda > 0 && o.lambda < kCmaesMinLambda)
          return sc.violation(o, "lambda",
                              "below the smallest population, 4 (or 0 for the default 4 + floor(3 ln n))");
        return std::nullopt;
      }};
  return s;
}

std::optional<std::string> CmaesOptions::validate() const { return cmaes_options_schema().validate(*this); }

int cmaes_default_lambda(int dim) {
  return 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(std::max(dim, 1)))));
}

int cmaes_first_lambda(const CmaesOptions& o, int dim) {
  return o.lambda > 0 ? o.lambda : cmaes_default_lambda(dim);
}

CmaesParameters cmaes_parameters(int n, int lambda) {
  CmaesParameters p;
  p.n = n;
  p.lambda = lambda;
  p.mu = lambda / 2;
  const double dn = n;
  Eigen::VectorXd wp(lambda);  // w'_i = ln((lambda + 1) / 2) - ln i   (eq. 49)
  for (int i = 0; i < lambda; ++i) wp[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
  double pos = 0.0, pos2 = 0.0, neg = 0.0, neg2 = 0.0;
  for (int i = 0; i < lambda; ++i) {
    if (i < p.mu) {
      pos += wp[i];
      pos2 += wp[i] * wp[i];
    } else {
      neg += wp[i];
      neg2 += wp[i] * wp[i];
    }
  }
  p.mu_eff = pos * pos / pos2;
  p.mu_eff_minus = neg2 > 0.0 ? neg * neg / neg2 : 0.0;
  const double alpha_cov = 2.0;
  p.c_1 = alpha_cov / ((dn + 1.3) * (dn + 1.3) + p.mu_eff);                      // eq. 57
  p.c_mu = std::min(1.0 - p.c_1, alpha_cov * (p.mu_eff - 2.0 + 1.0 / p.mu_eff) /  // eq. 58
                                     ((dn + 2.0) * (dn + 2.0) + alpha_cov * p.mu_eff / 2.0));
  // The negative weights' scale: min(alpha_mu^-, alpha_mueff^-, alpha_posdef^-)  (eq. 50-53).
  double alpha_min = 1.0 + 2.0 * p.mu_eff_minus / (p.mu_eff + 2.0);
  if (p.c_mu > 0.0) {
    alpha_min = std::min(alpha_min, 1.0 + p.c_1 / p.c_mu);
    alpha_min = std::min(alpha_min, (1.0 - p.c_1 - p.c_mu) / (dn * p.c_mu));
  }
  double sum_pos = 0.0, sum_neg = 0.0;
  for (int i = 0; i < lambda; ++i) (wp[i] >= 0.0 ? sum_pos : sum_neg) += std::abs(wp[i]);
  p.weights.resize(lambda);
  for (int i = 0; i < lambda; ++i)
    p.weights[i] = wp[i] >= 0.0 ? wp[i] / sum_pos : alpha_min * wp[i] / sum_neg;
  p.c_m = 1.0;                                                                   // eq. 54
  p.c_sigma = (p.mu_eff + 2.0) / (dn + p.mu_eff + 5.0);                         // eq. 55
  p.d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((p.mu_eff - 1.0) / (dn + 1.0)) - 1.0) + p.c_sigma;
  p.c_c = (4.0 + p.mu_eff / dn) / (dn + 4.0 + 2.0 * p.mu_eff / dn);             // eq. 56
  p.chi_n = std::sqrt(dn) * (1.0 - 1.0 / (4.0 * dn) + 1.0 / (21.0 * dn * dn));
  return p;
}

double cmaes_reflect(double x) {
  if (x >= 0.0 && x <= 1.0) return x;
  if (!std::isfinite(x)) return 0.5;
  if (x >= -1.0 && x < 0.0) return -x;       // one face: exact
  if (x > 1.0 && x <= 2.0) return 2.0 - x;
  double y = x - 2.0 * std::floor(x / 2.0);  // in [0, 2)
  if (y > 1.0) y = 2.0 - y;
  return std::clamp(y, 0.0, 1.0);
}

// ---- the core ----------------------------------------------------------------------------

CmaesCore::CmaesCore(const Eigen::VectorXd& mean, double sigma, int lambda)
    : p_(cmaes_parameters(static_cast<int>(mean.size()), lambda)), mean_(mean), sigma_(sigma) {
  const Eigen::Index n = mean.size();
  C_ = Eigen::MatrixXd::Identity(n, n);
  B_ = Eigen::MatrixXd::Identity(n, n);
  inv_sqrt_C_ = Eigen::MatrixXd::Identity(n, n);
  D_ = Eigen::VectorXd::Ones(n);
  p_sigma_ = Eigen::VectorXd::Zero(n);
  p_c_ = Eigen::VectorXd::Zero(n);
}

const std::vector<Eigen::VectorXd>& CmaesCore::ask(Rng& rng) {
  const Eigen::Index n = mean_.size();
  samples_.assign(static_cast<std::size_t>(p_.lambda), Eigen::VectorXd(n));
  Eigen::VectorXd z(n);
  for (auto& x : samples_) {
    for (Eigen::Index j = 0; j < n; ++j) z[j] = rng.normal();
    x = mean_ + sigma_ * (B_ * D_.cwiseProduct(z));
  }
  return samples_;
}

std::vector<Eigen::VectorXd> CmaesCore::phenotypes() const {
  std::vector<Eigen::VectorXd> out = samples_;
  for (auto& x : out) x = x.unaryExpr([](double v) { return cmaes_reflect(v); });
  return out;
}

void CmaesCore::tell(const std::vector<double>& costs) {
  const std::vector<Eigen::VectorXd> samples = samples_;
  tell(samples, costs);
}

void CmaesCore::tell(const std::vector<Eigen::VectorXd>& samples, const std::vector<double>& costs_in) {
  const int lambda = p_.lambda;
  if (static_cast<int>(samples.size()) != lambda || static_cast<int>(costs_in.size()) != lambda)
    throw std::invalid_argument("CmaesCore::tell: expected " + std::to_string(lambda) + " samples and costs");
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> costs = costs_in;
  for (double& c : costs)
    if (std::isnan(c)) c = inf;
  std::vector<int> order(static_cast<std::size_t>(lambda));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return costs[a] < costs[b]; });

  const Eigen::Index n = mean_.size();
  const double dn = static_cast<double>(n);
  std::vector<Eigen::VectorXd> y(static_cast<std::size_t>(lambda));
  for (int i = 0; i < lambda; ++i) y[i] = (samples[order[i]] - mean_) / sigma_;

  Eigen::VectorXd yw = Eigen::VectorXd::Zero(n);  // eq. 41
  for (int i = 0; i < p_.mu; ++i) yw += p_.weights[i] * y[i];
  mean_ += p_.c_m * sigma_ * yw;

  p_sigma_ = (1.0 - p_.c_sigma) * p_sigma_ +
             std::sqrt(p_.c_sigma * (2.0 - p_.c_sigma) * p_.mu_eff) * (inv_sqrt_C_ * yw);  // eq. 43
  const double ps_norm = p_sigma_.norm();
  const double g = static_cast<double>(generation_);
  h_sigma_ = ps_norm / std::sqrt(1.0 - std::pow(1.0 - p_.c_sigma, 2.0 * (g + 1.0))) <
             (1.4 + 2.0 / (dn + 1.0)) * p_.chi_n;
  const double hs = h_sigma_ ? 1.0 : 0.0;
  p_c_ = (1.0 - p_.c_c) * p_c_ + hs * std::sqrt(p_.c_c * (2.0 - p_.c_c) * p_.mu_eff) * yw;  // eq. 45

  double weight_sum = 0.0;
  Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < lambda; ++i) {
    double w = p_.weights[i];
    weight_sum += w;
    if (w < 0.0) {
      const double sq = (inv_sqrt_C_ * y[i]).squaredNorm();
      w *= dn / std::max(sq, 1e-300);  // eq. 46
    }
    rank_mu.noalias() += w * (y[i] * y[i].transpose());
  }
  const double delta = (1.0 - hs) * p_.c_c * (2.0 - p_.c_c);
  C_ = (1.0 + p_.c_1 * delta - p_.c_1 - p_.c_mu * weight_sum) * C_ +
       p_.c_1 * (p_c_ * p_c_.transpose()) + p_.c_mu * rank_mu;  // eq. 47

  sigma_ *= std::exp(p_.c_sigma / p_.d_sigma * (ps_norm / p_.chi_n - 1.0));  // eq. 44
  // Flat fitness: a plateau gives no ranking; widen the search (the tutorial's code).
  const int k = static_cast<int>(std::ceil(0.7 * lambda)) - 1;
  flat_ = costs[order[0]] == costs[order[std::max(k, 0)]];
  if (flat_) sigma_ *= std::exp(0.2 + p_.c_sigma / p_.d_sigma);

  // Translations by 2 are a symmetry of the mirrored objective: keep the mean near the cube.
  for (Eigen::Index j = 0; j < n; ++j)
    if (std::isfinite(mean_[j])) mean_[j] -= 2.0 * std::floor((mean_[j] + 0.5) / 2.0);

  ++generation_;
  best_history_.push_back(costs[order[0]]);
  last_costs_ = costs;
  decompose();
}

void CmaesCore::decompose() {
  const Eigen::MatrixXd sym = 0.5 * (C_ + C_.transpose());
  if (!sym.allFinite() || !std::isfinite(sigma_) || !(sigma_ > 0.0) || !mean_.allFinite()) {
    numerical_trouble_ = true;
    return;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  if (es.info() != Eigen::Success) {
    numerical_trouble_ = true;
    return;
  }
  const Eigen::VectorXd d2 = es.eigenvalues().cwiseMax(1e-300);
  B_ = es.eigenvectors();
  D_ = d2.cwiseSqrt();
  C_ = B_ * d2.asDiagonal() * B_.transpose();
  inv_sqrt_C_ = B_ * D_.cwiseInverse().asDiagonal() * B_.transpose();
}

std::optional<std::string> CmaesCore::should_end(double tol_fun, double tol_x) const {
  if (numerical_trouble_) return std::string("numerical trouble (non-finite state)");
  const Eigen::Index n = mean_.size();
  const long window = 10 + static_cast<long>(std::ceil(30.0 * static_cast<double>(n) / p_.lambda));
  if (tol_fun > 0.0 && generation_ >= window) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = best_history_.size() - static_cast<std::size_t>(window); i < best_history_.size(); ++i) {
      lo = std::min(lo, best_history_[i]);
      hi = std::max(hi, best_history_[i]);
    }
    for (double c : last_costs_) {
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
    if (hi - lo < tol_fun || (std::isinf(lo) && lo == hi)) return std::string("tol_fun");
  }
  if (tol_x > 0.0) {
    const double spread = std::max(p_c_.cwiseAbs().maxCoeff(), C_.diagonal().cwiseSqrt().maxCoeff());
    if (sigma_ * spread < tol_x) return std::string("tol_x");
  }
  if (generation_ > 0) {
    const Eigen::Index axis = static_cast<Eigen::Index>(generation_ % n);
    const Eigen::VectorXd moved = mean_ + 0.1 * sigma_ * D_[axis] * B_.col(axis);
    if (moved == mean_) return std::string("no_effect_axis");
    for (Eigen::Index j = 0; j < n; ++j)
      if (mean_[j] + 0.2 * sigma_ * std::sqrt(C_(j, j)) == mean_[j]) return std::string("no_effect_coord");
  }
  const double dmax = D_.maxCoeff(), dmin = D_.minCoeff();
  if (dmax * dmax > 1e14 * dmin * dmin) return std::string("condition_cov");
  if (sigma_ * dmax > 10.0) return std::string("tol_up_sigma");
  return std::nullopt;
}

// ---- the optimizer -----------------------------------------------------------------------

CmaesSearch::CmaesSearch(CmaesOptions options, std::uint64_t seed) : options_(options), seed_(seed) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
}

OptimizerResult CmaesSearch::minimize(const BatchObjective& objective, int dim,
                                      const std::optional<Eigen::VectorXd>& x0_unit,
                                      const StopCriteria& stop, const RunHooks& hooks) {
  check_minimize_arguments(dim, x0_unit, stop);
  const int lambda0 = cmaes_first_lambda(options_, dim);
  if (stop.max_evaluations > 0 && stop.max_evaluations < lambda0) {
    std::ostringstream os;
    os << "CMA-ES: stop.max_evaluations = " << stop.max_evaluations
       << " is less than one generation of lambda = " << lambda0 << " points";
    throw std::invalid_argument(os.str());
  }
  const double inf = std::numeric_limits<double>::infinity();
  runs_.clear();

  Rng rng(seed_);
  RunMonitor monitor(stop, hooks);
  OptimizerResult result;
  result.best_cost = inf;

  long large_evals = 0, small_evals = 0;
  int large_restarts = 0, restarts = 0;
  int last_large_lambda = lambda0;

  // Plans the next run: false when no restart is left.
  auto plan_restart = [&](CmaesRunInfo& next) -> bool {
    switch (options_.restarts) {
      case CmaesRestarts::None: return false;
      case CmaesRestarts::Ipop:
        if (restarts >= options_.max_restarts) return false;
        next.large = true;
        next.lambda = lambda0 << (restarts + 1);
        next.sigma0 = options_.sigma0;
        return true;
      case CmaesRestarts::Bipop:
        if (small_evals < large_evals) {
          const double u = rng.uniform();
          const double u2 = rng.uniform();
          next.large = false;
          const double ratio = 0.5 * static_cast<double>(last_large_lambda) / lambda0;
          next.lambda = std::max(kCmaesMinLambda,
                                 static_cast<int>(std::floor(lambda0 * std::pow(ratio, u * u))));
          next.sigma0 = options_.sigma0 * std::pow(10.0, -2.0 * u2);
          return true;
        }
        if (large_restarts >= options_.max_restarts) return false;
        next.large = true;
        next.lambda = lambda0 << (large_restarts + 1);
        next.sigma0 = options_.sigma0;
        return true;
    }
    return false;
  };

  const char* stage = "the objective";
  std::optional<StopReason> reason;
  try {
    CmaesRunInfo info;
    info.lambda = lambda0;
    info.sigma0 = options_.sigma0;
    info.large = true;
    Eigen::VectorXd start = x0_unit ? *x0_unit : Eigen::VectorXd::Constant(dim, 0.5);
    while (!reason) {
      CmaesCore core(start, info.sigma0, info.lambda);
      runs_.push_back(info);
      CmaesRunInfo& run = runs_.back();
      std::vector<double> costs;
      while (true) {
        core.ask(rng);
        const std::vector<Eigen::VectorXd> points = core.phenotypes();
        stage = "the objective";
        evaluate_batch(objective, points, costs, result);
        keep_best(points, costs, result);
        run.evaluations += static_cast<long>(points.size());
        (run.large ? large_evals : small_evals) += static_cast<long>(points.size());
        core.tell(costs);
        ++result.generations;
        stage = "the on_batch hook";
        monitor.record(result, result.generations, costs);
        stage = "the should_stop hook";
        if (auto end = core.should_end(options_.tol_fun, options_.tol_x)) {
          run.ended_by = *end;
          break;
        }
        if ((reason = monitor.check(result, true, run.lambda))) break;
      }
      if (reason) break;
      CmaesRunInfo next;
      const bool again = plan_restart(next);
      if (!again) {
        reason = monitor.check(result, true, 0);
        if (!reason) {
          reason = StopReason::Converged;
          result.message = "CMA-ES: " + run.ended_by + " after " + std::to_string(runs_.size()) +
                           (runs_.size() == 1 ? " run" : " runs");
        }
        break;
      }
      if ((reason = monitor.check(result, true, next.lambda))) break;
      ++restarts;
      if (next.large) {
        ++large_restarts;
        last_large_lambda = next.lambda;
      }
      for (int j = 0; j < dim; ++j) start[j] = rng.uniform();
      info = next;
    }
  } catch (...) {
    fail_with_current_exception(result, stage);
    reason = StopReason::Failed;
  }
  result.reason = *reason;
  result.elapsed_s = monitor.elapsed_s();
  return result;
}

}  // namespace quadtune
