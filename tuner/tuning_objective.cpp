#include "tuner/tuning_objective.hpp"

#include <cmath>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace quadtune {

struct TuningObjective::Arena {
  explicit Arena(int n) : arena(n) {}
  tbb::task_arena arena;
};

TuningObjective::TuningObjective(const JobSpec& job, int threads) : job_(job) {
  threads_ = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  arena_ = std::make_unique<Arena>(threads_);
  for (const JobScenario& s : job_.scenarios) weight_sum_ += s.weight;
}

TuningObjective::~TuningObjective() = default;

double TuningObjective::run_one(const GainSet& gains, size_t scenario, bool* diverged) const {
  const JobScenario& js = job_.scenarios[scenario];
  const RunSummary r = simulate(js.scenario, gains);
  if (diverged) *diverged = r.diverged;
  // A non-finite objective cannot come from a completed run, but an optimizer must never see
  // a NaN: treat it as the earliest divergence.
  return std::isfinite(r.objective) ? r.objective
                                    : divergence_penalty(js.scenario.divergence, 0.0, r.Ts);
}

void TuningObjective::evaluate(const std::vector<Eigen::VectorXd>& unit_points,
                               std::vector<double>& costs) {
  const size_t n = unit_points.size(), S = job_.scenarios.size();
  costs.assign(n, 0.0);
  scratch_.assign(n * S, 0.0);
  diverged_scratch_.assign(n * S, 0);
  gains_scratch_.resize(n);
  for (size_t i = 0; i < n; ++i)
    gains_scratch_[i] = job_.gains_at(job_.space.to_params(unit_points[i]));
  arena_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n * S, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        bool div = false;
        scratch_[k] = run_one(gains_scratch_[k / S], k % S, &div);
        diverged_scratch_[k] = div ? 1 : 0;
      }
    });
  });
  for (size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    for (size_t s = 0; s < S; ++s) {
      sum += job_.scenarios[s].weight * scratch_[i * S + s];
      diverged_ += diverged_scratch_[i * S + s];
    }
    costs[i] = sum / weight_sum_;
  }
  simulations_ += static_cast<long>(n * S);
}

double TuningObjective::cost_of_params(const Eigen::VectorXd& params) const {
  const GainSet g = job_.gains_at(params);
  double sum = 0.0;
  for (size_t s = 0; s < job_.scenarios.size(); ++s)
    sum += job_.scenarios[s].weight * run_one(g, s, nullptr);
  return sum / weight_sum_;
}

std::vector<RunSummary> TuningObjective::summaries_of_params(const Eigen::VectorXd& params) const {
  const GainSet g = job_.gains_at(params);
  std::vector<RunSummary> out;
  for (const JobScenario& js : job_.scenarios) out.push_back(simulate(js.scenario, g));
  return out;
}

}  // namespace quadtune
