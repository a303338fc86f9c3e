#include "tuner/batch_evaluator.hpp"

#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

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

struct BatchEvaluator::Arena {
  explicit Arena(int threads)
      : arena(threads == 0 ? tbb::task_arena::automatic : threads) {}
  tbb::task_arena arena;
};

BatchEvaluator::BatchEvaluator(PointObjective f, BatchEvaluatorOptions options)
    : f_(std::move(f)), options_(options) {
  if (auto err = options_.validate()) throw std::invalid_argument(*err);
  if (!f_) throw std::invalid_argument("BatchEvaluator: empty objective");
  if (options_.threads != 1) arena_ = std::make_unique<Arena>(options_.threads);
}

BatchEvaluator::~BatchEvaluator() = default;

void BatchEvaluator::operator()(const std::vector<Eigen::VectorXd>& points,
                                std::vector<double>& costs) {
  const std::size_t n = points.size();
  costs.assign(n, 0.0);
  // Per-index failure notes, filled in parallel and read in index order afterwards.
  enum : unsigned char { kOk, kNonFinite, kThrew };
  std::vector<unsigned char> status(n, kOk);
  std::vector<std::string> what(n);

  auto eval_one = [&](std::size_t i) {
    try {
      const double c = f_(points[i]);
      if (std::isfinite(c)) {
        costs[i] = c;
      } else {
        costs[i] = options_.penalty;
        status[i] = kNonFinite;
        std::ostringstream os;
        os << "cost " << c;
        what[i] = os.str();
      }
    } catch (const std::exception& e) {
      costs[i] = options_.penalty;
      status[i] = kThrew;
      what[i] = e.what();
    } catch (...) {
      costs[i] = options_.penalty;
      status[i] = kThrew;
      what[i] = "unknown exception";
    }
  };

  if (!arena_) {
    for (std::size_t i = 0; i < n; ++i) eval_one(i);
  } else {
    arena_->arena.execute([&] {
      // One task per point: each may be a whole simulation, so balance beats batching.
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, 1),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) eval_one(i);
          },
          tbb::simple_partitioner());
    });
  }

  evaluations_ += static_cast<long>(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (status[i] == kOk) continue;
    if (status[i] == kNonFinite) ++nan_count_;
    if (status[i] == kThrew) ++exception_count_;
    if (first_error_.empty()) first_error_ = "point " + std::to_string(i) + ": " + what[i];
  }
}

BatchObjective BatchEvaluator::objective() {
  return [this](const std::vector<Eigen::VectorXd>& points, std::vector<double>& costs) {
    (*this)(points, costs);
  };
}

}  // namespace quadtune
