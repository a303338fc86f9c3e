#pragma once
// A fixed set of worker threads draining a queue that holds at most `capacity` waiting tasks.
// A task offered while the queue is full is refused and counted, never queued: the caller
// still holds it and decides what refusing means (quadtune serve answers 503 and closes the
// connection, app/http_server.cpp). So neither the threads nor the memory grow with the load;
// what is offered beyond threads + capacity at once is turned away at once instead of waiting
// behind everything before it.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace quadtune {

struct TaskQueueStats {
  std::size_t threads = 0;   ///< worker threads (fixed)
  std::size_t capacity = 0;  ///< tasks that may wait for a worker
  std::size_t pending = 0;   ///< waiting now
  std::size_t busy = 0;      ///< running now
  std::uint64_t accepted = 0;  ///< queued since the start
  std::uint64_t refused = 0;   ///< offered while the queue was full
};

class BoundedTaskQueue {
 public:
  /// Starts `threads` workers. Throws std::invalid_argument when threads or capacity is 0:
  /// every task passes through the queue, so either would leave nothing ever run.
  BoundedTaskQueue(std::size_t threads, std::size_t capacity);
  /// shutdown().
  ~BoundedTaskQueue();
  BoundedTaskQueue(const BoundedTaskQueue&) = delete;
  BoundedTaskQueue& operator=(const BoundedTaskQueue&) = delete;

  /// Queues `task` (moved from) unless `capacity` tasks are already waiting or the queue is shut
  /// down; then returns false, counts a refusal and leaves `task` as it was. A task must not
  /// throw: as with std::thread, that ends the program.
  bool try_enqueue(std::function<void()>& task);

  /// Runs every task still queued, then joins the workers; later offers are refused. Call it
  /// again as often as you like, but from one thread at a time and never from a task.
  void shutdown();

  [[nodiscard]] TaskQueueStats stats() const;
  /// Tasks waiting now (the cheap part of stats(), for callers that poll it).
  [[nodiscard]] std::size_t pending() const;

 private:
  void work();

  const std::size_t thread_count_;
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> tasks_;
  std::size_t busy_ = 0;
  std::uint64_t accepted_ = 0;
  std::uint64_t refused_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace quadtune
