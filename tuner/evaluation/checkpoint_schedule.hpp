#pragma once
// When a run writes its checkpoint.
//
// A checkpoint fsyncs the log, then writes and renames checkpoint.json (three fsyncs). On the
// project's virtual machine that costs milliseconds, and with a checkpoint after every batch of
// eight runs it was a tenth to a quarter of a nominal tuning's time (bench/results/checkpoints).
// So a run checkpoints after its first live batch (a resumable run exists from then on), then
// after the first batch that ends `seconds` after the last checkpoint, or `every` batches after
// it when that comes first, and always at a stop. A crash loses at most the batches since the
// last checkpoint; a resume evaluates them again, to the same result (checkpoint.hpp).
#include <chrono>
#include <optional>

namespace quadtune {

class CheckpointSchedule {
 public:
  /// `seconds` <= 0: after every batch. `every` <= 0: by time alone.
  CheckpointSchedule(double seconds, long every) : seconds_(seconds), every_(every) {}

  /// Called after each live batch; true when this one is to be checkpointed (the count and the
  /// clock then start again).
  bool due() {
    ++batches_;
    const Clock::time_point now = Clock::now();
    const bool due = !last_ || seconds_ <= 0.0 || (every_ > 0 && batches_ >= every_) ||
                     std::chrono::duration<double>(now - *last_).count() >= seconds_;
    if (due) {
      last_ = now;
      batches_ = 0;
    }
    return due;
  }

 private:
  using Clock = std::chrono::steady_clock;
  double seconds_;
  long every_;
  long batches_ = 0;
  std::optional<Clock::time_point> last_;
};

}  // namespace quadtune
