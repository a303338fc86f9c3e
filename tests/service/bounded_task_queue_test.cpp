// BoundedTaskQueue (service/bounded_task_queue.hpp): queued work runs on the fixed workers; an
// offer while `capacity` tasks wait is refused, counted and left with the caller; shutdown runs
// what was queued and refuses what comes after.
#include "service/bounded_task_queue.hpp"

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <set>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

using quadtune::BoundedTaskQueue;
using quadtune::TaskQueueStats;

namespace {

using namespace std::chrono_literals;

// Polls `done` for up to 10 s: the workers are real threads on a shared machine.
bool eventually(const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return done();
}

TEST(BoundedTaskQueue, QueuedWorkRunsOnTheWorkers) {
  BoundedTaskQueue q(3, 100);
  std::atomic<int> ran{0};
  std::mutex m;
  std::set<std::thread::id> ids;
  for (int i = 0; i < 50; ++i) {
    std::function<void()> task = [&] {
      {
        std::lock_guard lock(m);
        ids.insert(std::this_thread::get_id());
      }
      ++ran;
    };
    ASSERT_TRUE(q.try_enqueue(task)) << i;
  }
  q.shutdown();
  EXPECT_EQ(ran.load(), 50);
  EXPECT_FALSE(ids.count(std::this_thread::get_id())) << "a task ran on the caller's thread";
  EXPECT_LE(ids.size(), 3u);
  const TaskQueueStats s = q.stats();
  EXPECT_EQ(s.threads, 3u);
  EXPECT_EQ(s.capacity, 100u);
  EXPECT_EQ(s.accepted, 50u);
  EXPECT_EQ(s.refused, 0u);
  EXPECT_EQ(s.pending, 0u);
  EXPECT_EQ(s.busy, 0u);
}

TEST(BoundedTaskQueue, AnOfferBeyondCapacityIsRefusedCountedAndLeftWithTheCaller) {
  BoundedTaskQueue q(1, 2);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<int> ran{0};
  std::function<void()> blocker = [&] {
    released.wait_for(20s);
    ++ran;
  };
  ASSERT_TRUE(q.try_enqueue(blocker));
  ASSERT_TRUE(eventually([&] { return q.stats().busy == 1; })) << "the worker never started";

  std::function<void()> count = [&] { ++ran; };
  std::function<void()> first = count, second = count;
  EXPECT_TRUE(q.try_enqueue(first));
  EXPECT_TRUE(q.try_enqueue(second));
  EXPECT_EQ(q.pending(), 2u);

  bool refused_ran = false;
  std::function<void()> third = [&] { refused_ran = true; };
  EXPECT_FALSE(q.try_enqueue(third));
  EXPECT_FALSE(q.try_enqueue(third));
  ASSERT_TRUE(third) << "a refused task must stay with the caller (quadtune serve closes its socket)";
  third();
  EXPECT_TRUE(refused_ran);

  TaskQueueStats s = q.stats();
  EXPECT_EQ(s.pending, 2u);
  EXPECT_EQ(s.busy, 1u);
  EXPECT_EQ(s.accepted, 3u);
  EXPECT_EQ(s.refused, 2u);

  release.set_value();
  ASSERT_TRUE(eventually([&] { return ran.load() == 3; })) << "queued work did not run";
  // Room again once the queue has drained.
  std::function<void()> fourth = count;
  EXPECT_TRUE(q.try_enqueue(fourth));
  q.shutdown();
  EXPECT_EQ(ran.load(), 4);
  s = q.stats();
  EXPECT_EQ(s.accepted, 4u);
  EXPECT_EQ(s.refused, 2u);
}

TEST(BoundedTaskQueue, ShutdownRunsWhatWasQueuedThenRefuses) {
  std::atomic<int> ran{0};
  BoundedTaskQueue q(1, 10);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::function<void()> blocker = [&] { released.wait_for(20s); };
  ASSERT_TRUE(q.try_enqueue(blocker));
  for (int i = 0; i < 5; ++i) {
    std::function<void()> task = [&] { ++ran; };
    ASSERT_TRUE(q.try_enqueue(task));
  }
  std::thread stopper([&] { q.shutdown(); });
  std::this_thread::sleep_for(20ms);
  release.set_value();
  stopper.join();
  EXPECT_EQ(ran.load(), 5) << "a task queued before shutdown owns something only it releases";
  std::function<void()> late = [&] { ++ran; };
  EXPECT_FALSE(q.try_enqueue(late));
  EXPECT_TRUE(late);
  EXPECT_EQ(q.stats().refused, 1u);
  q.shutdown();  // again: nothing left to join
}

TEST(BoundedTaskQueue, NoWorkersOrNoRoomIsAnError) {
  // Every task passes through the queue, so without room nothing could ever run.
  EXPECT_THROW(BoundedTaskQueue(0, 10), std::invalid_argument);
  EXPECT_THROW(BoundedTaskQueue(2, 0), std::invalid_argument);
}

}  // namespace
