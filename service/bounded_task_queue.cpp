#include "service/bounded_task_queue.hpp"

#include <stdexcept>
#include <utility>

namespace quadtune {

BoundedTaskQueue::BoundedTaskQueue(std::size_t threads, std::size_t capacity)
    : thread_count_(threads), capacity_(capacity) {
  if (threads == 0) throw std::invalid_argument("BoundedTaskQueue: threads must be at least 1");
  if (capacity == 0) throw std::invalid_argument("BoundedTaskQueue: capacity must be at least 1");
  threads_.reserve(threads);
  for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this] { work(); });
}

BoundedTaskQueue::~BoundedTaskQueue() { shutdown(); }

bool BoundedTaskQueue::try_enqueue(std::function<void()>& task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || tasks_.size() >= capacity_) {
      ++refused_;
      return false;
    }
    tasks_.push_back(std::move(task));
    ++accepted_;
  }
  ready_.notify_one();
  return true;
}

void BoundedTaskQueue::shutdown() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

TaskQueueStats BoundedTaskQueue::stats() const {
  std::lock_guard lock(mutex_);
  TaskQueueStats s;
  s.threads = thread_count_;
  s.capacity = capacity_;
  s.pending = tasks_.size();
  s.busy = busy_;
  s.accepted = accepted_;
  s.refused = refused_;
  return s;
}

std::size_t BoundedTaskQueue::pending() const {
  std::lock_guard lock(mutex_);
  return tasks_.size();
}

void BoundedTaskQueue::work() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      // What was queued before the shutdown still runs: for the server each task owns a
      // socket that only the task closes.
      if (tasks_.empty()) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
      ++busy_;
    }
    task();
    std::lock_guard lock(mutex_);
    --busy_;
  }
}

}  // namespace quadtune
