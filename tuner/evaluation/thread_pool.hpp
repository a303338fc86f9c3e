#pragma once
// Runs fn(i) for every index of a batch on a fixed number of TBB threads, one task per index
// (each may be a whole simulation: balance matters more than batching). The caller writes
// results by index, so the schedule can never change a result.
#include <cstddef>
#include <functional>
#include <memory>

namespace quadtune {

class ThreadPool {
 public:
  /// threads = 0: all cores; 1: serial, on the calling thread.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  void for_each(std::size_t n, const std::function<void(std::size_t)>& fn);
  /// As for_each, but every index runs even when some throw; then the exception of the lowest
  /// index that threw is rethrown. For batches of whole runs, whose finished ones must be kept.
  void for_each_all(std::size_t n, const std::function<void(std::size_t)>& fn);

  /// The number of threads actually used (0 resolved to the core count).
  [[nodiscard]] int threads() const { return threads_; }

 private:
  int threads_;
  struct Arena;  // the tbb::task_arena, kept out of this header
  std::unique_ptr<Arena> arena_;
};

}  // namespace quadtune
