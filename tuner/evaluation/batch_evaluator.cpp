#include "tuner/evaluation/batch_evaluator.hpp"

#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "tuner/evaluation/guarded.hpp"

namespace quadtune {

std::optional<std::string> BatchEvaluatorOptions::validate() const {
  std::ostringstream os;
  if (threads < 0) {
    os << "evaluator.threads = " << threads << ": must be >= 0 (0 = all cores)";
    return os.str();
  }
  if (!std::isfinite(penalty)) {
    os << "evaluator.penalty = " << penalty << ": must be finite";
    return os.str();
  }
  return std::nullopt;
}

BatchEvaluator::BatchEvaluator(PointObjective f, BatchEvaluatorOptions options)
    : f_(std::move(f)), options_(options) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
  if (!f_) throw std::invalid_argument("BatchEvaluator: empty objective");
  pool_ = std::make_unique<ThreadPool>(options_.threads);
}

BatchEvaluator::~BatchEvaluator() = default;

void BatchEvaluator::operator()(const std::vector<Eigen::VectorXd>& points,
                                std::vector<double>& costs) {
  const std::size_t n = points.size();
  costs.assign(n, 0.0);
  // Per-index outcomes, filled in parallel and read in index order afterwards.
  std::vector<Guarded> out(n);
  pool_->for_each(n, [&](std::size_t i) {
    out[i] = guarded([&] { return f_(points[i]); }, options_.penalty);
    costs[i] = out[i].cost;
  });

  evaluations_ += static_cast<long>(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i].failure == Guarded::None) continue;
    if (out[i].failure == Guarded::NonFinite) ++nan_count_;
    if (out[i].failure == Guarded::Threw) ++exception_count_;
    if (first_error_.empty()) first_error_ = "point " + std::to_string(i) + ": " + out[i].what;
  }
}

BatchObjective BatchEvaluator::objective() {
  return [this](const std::vector<Eigen::VectorXd>& points, std::vector<double>& costs) {
    (*this)(points, costs);
  };
}

}  // namespace quadtune
