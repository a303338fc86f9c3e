#include "tuner/tuning_objective.hpp"

#include <algorithm>
#include <stdexcept>

#include "tuner/thread_backend.hpp"

namespace quadtune {

TuningObjective::TuningObjective(const JobSpec& job, int threads)
    : TuningObjective(job, std::make_unique<ThreadBackend>(threads)) {}

TuningObjective::TuningObjective(const JobSpec& job, std::unique_ptr<SimulationBackend> backend)
    : job_(job), backend_(std::move(backend)) {
  setups_.reserve(job.scenarios.size());  // cases_ point into it: no reallocation after this
  for (const JobScenario& s : job.scenarios) setups_.push_back(s.scenario.setup());
  for (size_t i = 0; i < job.scenarios.size(); ++i) {
    cases_.push_back({&setups_[i], job.scenarios[i].scenario.sample()});
    weights_.push_back(job.scenarios[i].weight);
    weight_sum_ += job.scenarios[i].weight;
  }
  base_values_ = ordered_gain_values(job.base_gains);
  const std::vector<std::string> names = gain_names(job.controller);
  for (const std::string& free : job.space.names) {
    const auto it = std::find(names.begin(), names.end(), free);
    if (it == names.end()) throw std::invalid_argument("free gain " + free + " is not a gain of the controller");
    free_slots_.push_back(it - names.begin());
  }
}

TuningObjective::~TuningObjective() = default;

Candidate TuningObjective::candidate_at(const Eigen::VectorXd& params) const {
  Eigen::VectorXd v = base_values_;
  for (size_t i = 0; i < free_slots_.size(); ++i) v[free_slots_[i]] = params[static_cast<Eigen::Index>(i)];
  Candidate c;
  try {
    // Every case of a job shares the nominal model and the controller options.
    const SimSetup& s = setups_.front();
    c.controller.emplace(make_controller(job_.controller, v, ControllerContext{s.nominal, s.controller}));
  } catch (const std::exception& e) {
    c.error = e.what();
  }
  return c;
}

double TuningObjective::aggregate(std::span<const RunOutcome> outcomes) const {
  double sum = 0.0;
  for (size_t s = 0; s < outcomes.size(); ++s) sum += weights_[s] * outcomes[s].cost;
  return sum / weight_sum_;
}

void TuningObjective::evaluate(const std::vector<Eigen::VectorXd>& unit_points,
                               std::vector<double>& costs) {
  const size_t n = unit_points.size(), S = cases_.size();
  costs.assign(n, 0.0);
  candidates_.clear();
  for (const Eigen::VectorXd& u : unit_points) candidates_.push_back(candidate_at(job_.space.to_params(u)));
  outcomes_.assign(n * S, RunOutcome{});
  backend_->run(candidates_, cases_, outcomes_);
  for (size_t i = 0; i < n; ++i) {
    const std::span<const RunOutcome> row(outcomes_.data() + i * S, S);
    costs[i] = aggregate(row);
    for (const RunOutcome& o : row) {
      diverged_ += o.diverged ? 1 : 0;
      failed_ += o.failed ? 1 : 0;
    }
  }
  simulations_ += static_cast<long>(n * S);
}

double TuningObjective::cost_of_params(const Eigen::VectorXd& params) const {
  const Candidate c = candidate_at(params);
  std::vector<RunOutcome> row;
  for (const ScenarioCase& sc : cases_) row.push_back(run_pair(c, sc));
  return aggregate(row);
}

std::vector<RunSummary> TuningObjective::summaries_of_params(const Eigen::VectorXd& params) const {
  const Candidate c = candidate_at(params);
  if (!c.controller) throw std::invalid_argument(c.error);
  std::vector<RunSummary> out;
  for (const ScenarioCase& sc : cases_) out.push_back(simulate(*sc.setup, sc.sample, *c.controller));
  return out;
}

}  // namespace quadtune
