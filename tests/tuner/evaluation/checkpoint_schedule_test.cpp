// When a run checkpoints: after its first batch, then by time (or a batch count), never more
// often than asked. A crash between checkpoints only costs batches a resume evaluates again.
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tuner/evaluation/checkpoint_schedule.hpp"

namespace quadtune {
namespace {

constexpr double kNever = 1e9;  // seconds no test waits

TEST(CheckpointSchedule, TheFirstBatchIsAlwaysCheckpointed) {
  CheckpointSchedule s(kNever, 0);
  EXPECT_TRUE(s.due());
  for (int b = 0; b < 100; ++b) EXPECT_FALSE(s.due()) << b;
}

TEST(CheckpointSchedule, ZeroSecondsCheckpointsEveryBatch) {
  CheckpointSchedule s(0.0, 0);
  for (int b = 0; b < 10; ++b) EXPECT_TRUE(s.due()) << b;
}

TEST(CheckpointSchedule, ABatchCountCheckpointsEveryNthBatchAfterTheFirst) {
  CheckpointSchedule s(kNever, 3);
  std::string pattern;
  for (int b = 0; b < 10; ++b) pattern += s.due() ? 'c' : '.';
  EXPECT_EQ(pattern, "c..c..c..c");
}

TEST(CheckpointSchedule, TheFirstBatchToEndAfterTheIntervalIsCheckpointed) {
  CheckpointSchedule s(0.05, 0);
  EXPECT_TRUE(s.due());
  EXPECT_FALSE(s.due());  // microseconds later
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_TRUE(s.due());
  EXPECT_FALSE(s.due());  // the clock started again
}

TEST(CheckpointSchedule, TheCountStartsAgainAtACheckpointTheClockCalled) {
  CheckpointSchedule s(0.05, 3);
  EXPECT_TRUE(s.due());
  EXPECT_FALSE(s.due());
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_TRUE(s.due());   // by time, one batch after the first
  EXPECT_FALSE(s.due());  // the count is 1 of 3 again, not 3 of 3
  EXPECT_FALSE(s.due());
  EXPECT_TRUE(s.due());
}

}  // namespace
}  // namespace quadtune
