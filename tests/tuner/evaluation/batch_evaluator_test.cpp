#include "tuner/evaluation/batch_evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"

namespace quadtune {
namespace {

std::vector<Eigen::VectorXd> random_points(int n, int d, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::VectorXd> p(static_cast<std::size_t>(n), Eigen::VectorXd::Zero(d));
  for (auto& x : p)
    for (int j = 0; j < d; ++j) x[j] = rng.uniform();
  return p;
}

double wiggly(const Eigen::VectorXd& x) {
  double s = 0.0;
  for (int k = 0; k < 2000; ++k) s += std::sin(k * x.sum()) / (k + 1.0);
  return s;
}

TEST(BatchEvaluatorOptions, DefaultsAreValid) {
  const BatchEvaluatorOptions o;
  EXPECT_FALSE(o.validate());
  EXPECT_EQ(o.penalty, 1e12);
  BatchEvaluatorOptions bad;
  bad.threads = -2;
  EXPECT_EQ(bad.validate().value_or(""), "evaluator.threads = -2: must be >= 0 (0 = all cores)");
  bad = {};
  bad.penalty = std::numeric_limits<double>::infinity();
  EXPECT_EQ(bad.validate().value_or(""), "evaluator.penalty = inf: must be finite");
}

TEST(BatchEvaluator, GivesIdenticalCostsOnOneTwoAndAllThreads) {
  const auto points = random_points(64, 4, 1);
  std::vector<double> c1, c2, c0;
  BatchEvaluator(wiggly, {1, 1e12})(points, c1);
  BatchEvaluator(wiggly, {2, 1e12})(points, c2);
  BatchEvaluator(wiggly, {0, 1e12})(points, c0);
  ASSERT_EQ(c1.size(), 64u);
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(c1, c0);
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(c1[i], wiggly(points[i]));
}

// Scheduler-independent: the first call waits until a second one is in flight (a rendezvous,
// not a time window), so the test passes as soon as the second thread runs at all, however
// loaded the machine; the 60 s limit only turns "never concurrent" into a failure instead of
// a hang. No call can see a third one in flight while the arena holds the evaluation to its
// 2 threads.
TEST(BatchEvaluator, RunsPointsConcurrentlyOnTwoThreads) {
  std::mutex mutex;
  std::condition_variable met_cv;
  int running = 0, peak = 0;
  bool met = false;
  BatchEvaluator ev(
      [&](const Eigen::VectorXd& x) {
        std::unique_lock<std::mutex> lock(mutex);
        peak = std::max(peak, ++running);
        if (running >= 2) {
          met = true;
          met_cv.notify_all();
        }
        met_cv.wait_for(lock, std::chrono::seconds(60), [&] { return met; });
        --running;
        return x.sum();
      },
      {2, 1e12});
  std::vector<double> c;
  ev(random_points(16, 2, 3), c);
  EXPECT_TRUE(met) << "no two calls were ever in flight together";
  EXPECT_EQ(peak, 2);  // the arena holds the evaluation to its 2 threads
}

TEST(BatchEvaluator, TurnsNaNAndExceptionsIntoAPenaltyAndCountsThem) {
  BatchEvaluator ev(
      [](const Eigen::VectorXd& x) {
        if (x[0] < 0.25) return std::numeric_limits<double>::quiet_NaN();
        if (x[0] > 0.75) throw std::runtime_error("diverged");
        return x[0];
      },
      {2, 1e6});
  std::vector<Eigen::VectorXd> p;
  for (double v : {0.5, 0.1, 0.9, 0.6, 0.2, 0.8}) p.push_back(Eigen::VectorXd::Constant(1, v));
  std::vector<double> c;
  ev(p, c);
  EXPECT_EQ(c, (std::vector<double>{0.5, 1e6, 1e6, 0.6, 1e6, 1e6}));
  EXPECT_EQ(ev.nan_count(), 2);
  EXPECT_EQ(ev.exception_count(), 2);
  EXPECT_EQ(ev.evaluations(), 6);
  EXPECT_EQ(ev.first_error(), "point 1: cost nan");
}

}  // namespace
}  // namespace quadtune
