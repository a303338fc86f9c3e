#include "tuner/evaluation/logged_objective.hpp"

namespace quadtune {

LoggedObjective::LoggedObjective(EvaluationLog& log, BatchObjective live, double previous_elapsed)
    : log_(log), live_(std::move(live)), previous_elapsed_(previous_elapsed),
      t0_(std::chrono::steady_clock::now()) {}

double LoggedObjective::session_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

double LoggedObjective::operator()(const std::vector<Eigen::VectorXd>& points,
                                   std::vector<double>& costs, std::uint64_t points_hash) {
  const auto a = std::chrono::steady_clock::now();
  live_(points, costs);
  live_time_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  live_evals_ += static_cast<long>(points.size());
  const double elapsed = previous_elapsed_ + session_seconds();
  log_.append({points_hash, elapsed, costs});
  return elapsed;
}

}  // namespace quadtune
