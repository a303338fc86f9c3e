#pragma once
// What the optimizer tests share: an objective that keeps every batch it was asked and the
// costs it gave back (to replay a run, or to check where points fell), and "the same run",
// compared exactly (wall time aside).
#include <algorithm>
#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "tuner/optimizers/optimizer.hpp"

namespace quadtune::testing {

struct BatchRecorder {
  std::function<double(const Eigen::VectorXd&)> f;
  std::vector<std::vector<Eigen::VectorXd>> batches;
  std::vector<std::vector<double>> costs;
  bool outside = false;  ///< some point asked lay outside the unit cube

  BatchObjective objective() {
    return [this](const std::vector<Eigen::VectorXd>& points, std::vector<double>& c) {
      batches.push_back(points);
      for (std::size_t i = 0; i < points.size(); ++i) {
        outside = outside || (points[i].array() < 0.0).any() || (points[i].array() > 1.0).any();
        c[i] = f(points[i]);
      }
      costs.push_back(c);
    };
  }

  /// The lowest cost among the first n evaluations told.
  double best_within(long n) const {
    double best = std::numeric_limits<double>::infinity();
    long seen = 0;
    for (const auto& batch : costs)
      for (double c : batch)
        if (seen++ < n) best = std::min(best, c);
    return best;
  }
};

/// A resumed run's objective (tuner/evaluation/checkpoint.hpp): answers the batches `logged` recorded, in
/// order, checking that each is asked again exactly, then evaluates `f` live.
struct ReplayThenLive {
  const BatchRecorder& logged;
  std::function<double(const Eigen::VectorXd&)> f;
  std::size_t next = 0;
  long live = 0;  ///< batches evaluated after the log ran out

  BatchObjective objective() {
    return [this](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) {
      if (next < logged.batches.size()) {
        ASSERT_EQ(p, logged.batches[next]);
        c = logged.costs[next++];
        return;
      }
      ++live;
      for (std::size_t i = 0; i < p.size(); ++i) c[i] = f(p[i]);
    };
  }
};

inline StopCriteria evaluations_budget(long n) {
  StopCriteria s;
  s.max_evaluations = n;
  return s;
}

inline void expect_same_optimizer_run(const OptimizerResult& a, const OptimizerResult& b) {
  EXPECT_EQ(a.best_unit, b.best_unit);
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.generations, b.generations);
  EXPECT_EQ(a.reason, b.reason);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].best, b.history[i].best);
    EXPECT_EQ(a.history[i].median, b.history[i].median);
    EXPECT_EQ(a.history[i].evaluations, b.history[i].evaluations);
    EXPECT_EQ(a.history[i].generation, b.history[i].generation);
  }
}

}  // namespace quadtune::testing
