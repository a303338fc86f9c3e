// ThreadPool::for_each_all: the pool of batches of whole runs (bench-optimizers, the MPI
// task ranks), which must keep every run that finished when another one fails.
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tuner/evaluation/thread_pool.hpp"

namespace quadtune {
namespace {

TEST(ThreadPool, ForEachAllRunsEveryIndexWhenSomeThrowThenRethrowsTheLowestIndexs) {
  for (int threads : {1, 2, 4}) {
    SCOPED_TRACE(threads);
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> ran(40);
    try {
      pool.for_each_all(ran.size(), [&](std::size_t i) {
        ++ran[i];
        if (i == 7 || i == 3 || i == 31) throw std::runtime_error("index " + std::to_string(i));
      });
      FAIL() << "nothing was rethrown";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "index 3");
    }
    for (std::size_t i = 0; i < ran.size(); ++i) EXPECT_EQ(ran[i].load(), 1) << i;
  }
}

TEST(ThreadPool, ForEachAllWithoutAFailureReturnsNormally) {
  ThreadPool pool(2);
  std::atomic<int> sum{0};
  pool.for_each_all(10, [&](std::size_t i) { sum += static_cast<int>(i); });
  EXPECT_EQ(sum.load(), 45);
}

}  // namespace
}  // namespace quadtune
