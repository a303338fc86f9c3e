#include "tuner/evaluation/thread_pool.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

namespace quadtune {

struct ThreadPool::Arena {
  explicit Arena(int n) : arena(n) {}
  tbb::task_arena arena;
};

ThreadPool::ThreadPool(int threads)
    : threads_(threads > 0 ? threads
                           : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))) {
  if (threads_ > 1) arena_ = std::make_unique<Arena>(threads_);
}

ThreadPool::~ThreadPool() = default;

void ThreadPool::for_each(std::size_t n, const std::function<void(std::size_t)>& fn) {
  if (!arena_) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  arena_->arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) fn(i);
        },
        tbb::simple_partitioner());
  });
}

void ThreadPool::for_each_all(std::size_t n, const std::function<void(std::size_t)>& fn) {
  std::exception_ptr failure;
  std::size_t failed_at = n;
  std::mutex mutex;
  for_each(n, [&](std::size_t i) {
    try {
      fn(i);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (i < failed_at) failure = std::current_exception(), failed_at = i;
    }
  });
  if (failure) std::rethrow_exception(failure);
}

}  // namespace quadtune
