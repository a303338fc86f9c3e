#include "tuner/evaluation/replay_objective.hpp"

#include <string>

#include "tuner/jobs/run_directory.hpp"

namespace quadtune {

ReplayObjective::ReplayObjective(const std::vector<LoggedBatch>& replay, LoggedObjective& live,
                                 std::filesystem::path run_dir, std::size_t values_per_point)
    : replay_(replay), live_(live), run_dir_(std::move(run_dir)), stride_(values_per_point) {}

void ReplayObjective::operator()(const std::vector<Eigen::VectorXd>& points,
                                 std::vector<double>& costs) {
  const std::uint64_t h = hash_points(points);
  if (next_ < replay_.size()) {
    const LoggedBatch& b = replay_[next_];
    if (b.points_hash != h || b.costs.size() != points.size() * stride_)
      throw TuneError(run_dir_.string() + ": the checkpoint does not match this run (batch " +
                      std::to_string(next_ + 1) +
                      " asked for other points); was it made by another version?");
    costs = b.costs;
    last_elapsed_ = b.elapsed_s;
    last_replayed_ = true;
    ++next_;
    return;
  }
  last_elapsed_ = live_(points, costs, h);
  last_replayed_ = false;
}

BatchObjective ReplayObjective::objective() {
  return [this](const std::vector<Eigen::VectorXd>& p, std::vector<double>& c) { (*this)(p, c); };
}

}  // namespace quadtune
