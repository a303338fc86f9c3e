#include "tuner/evaluation/tuning_objective.hpp"

#include <algorithm>
#include <stdexcept>

#include "tuner/robust/constraints.hpp"

#include "core/px4/px4_gains.hpp"
#include "tuner/evaluation/thread_backend.hpp"

namespace quadtune {

TuningObjective::TuningObjective(const JobSpec& job, int threads)
    : TuningObjective(job, std::make_unique<ThreadBackend>(threads)) {}

TuningObjective::TuningObjective(const JobSpec& job, std::unique_ptr<SimulationBackend> backend)
    : job_(job), backend_(std::move(backend)), cases_(CaseSet::for_tuning(job)) {
  for (double w : cases_.weights()) weight_sum_ += w;
  // Theorem 1 at the nominal mass, at every drawn mass, and at both ends of the mass range
  // the set can draw: a held-out draw (validation) may be lighter or heavier than every
  // tuning draw, and (41)-(42) tighten as the mass grows.
  auto add_mass = [&](double m) {
    if (std::find(masses_.begin(), masses_.end(), m) == masses_.end()) masses_.push_back(m);
  };
  add_mass(job.scenarios.front().scenario.vehicle.m);
  for (const ScenarioCase& c : cases_.cases()) add_mass(c.sample.truth.m);
  for (const UncertainParameter& p : job.uncertainty.parameters)
    if (job.constraints.theorem1_mass_range && p.target->param == &QuadParams::m) {
      add_mass(p.distribution.lower());
      add_mass(p.distribution.upper());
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
  if (job_.controller == ControllerKind::PX4) {
    // The cascade's settings from the parameters, once per candidate (docs/px4.md#tuning-jobs).
    GainSet g = job_.base_gains;
    g.values = v;
    c.px4_values = v;
    try {
      c.px4 = std::make_shared<const px4::CascadeSettings>(
          px4::cascade_settings(px4::params_of(g), job_.px4->scenarios.front().run.step_us));
    } catch (const std::exception& e) {
      c.error = e.what();
    }
    return c;
  }
  try {
    // Every case of a job shares the nominal model and the controller options.
    const SimSetup& s = cases_.setup(0);
    c.controller.emplace(make_controller(job_.controller, v, ControllerContext{s.nominal, s.controller}));
  } catch (const std::exception& e) {
    c.error = e.what();
    return c;
  }
  if (job_.constraints.theorem1) {
    const double violation = theorem1_violation_of(std::get<PcController>(*c.controller).gains());
    if (violation > 0.0) c.fixed_cost = theorem1_penalty(cases_.setup(0).divergence, violation);
  }
  return c;
}

double TuningObjective::theorem1_violation_of(const PcGains& gains) const {
  return theorem1_violation(gains, masses_, job_.constraints.theorem1_options);
}

std::optional<double> TuningObjective::ruled_out_cost(std::span<const RunOutcome> outcomes) const {
  // A candidate with any run that diverged, failed or broke a limit costs the largest such
  // penalty: a robust objective must not average a crash away.
  std::optional<double> worst;
  for (size_t s = 0; s < outcomes.size(); ++s) {
    const RunOutcome& o = outcomes[s];
    double c = o.cost;
    bool bad = o.diverged || o.failed || !o.simulated;
    if (!bad && job_.constraints.any_run_limit()) {
      const double e = run_excess(job_.constraints, {o.infeasible_fraction, o.peak_current, o.peak_tilt});
      if (e > 0.0) {
        c = run_limit_penalty(cases_.cases()[s].setup->divergence, e);
        bad = true;
      }
    }
    if (bad) worst = worst ? std::max(*worst, c) : c;
  }
  return worst;
}

double TuningObjective::aggregate_cases(std::span<const double> costs) const {
  if (job_.aggregate.kind == AggregateKind::Mean) {
    // The weighted mean summed in case order, divided once: the form every earlier result has.
    double sum = 0.0;
    for (size_t s = 0; s < costs.size(); ++s) sum += cases_.weights()[s] * costs[s];
    return sum / weight_sum_;
  }
  return aggregate(job_.aggregate, costs, cases_.weights());
}

double TuningObjective::combine(std::span<const RunOutcome> outcomes) const {
  if (const auto worst = ruled_out_cost(outcomes)) return *worst;
  std::vector<double> costs(outcomes.size());
  for (size_t s = 0; s < outcomes.size(); ++s) costs[s] = outcomes[s].cost;
  return aggregate_cases(costs);
}

PointScore TuningObjective::score(std::span<const RunOutcome> outcomes) const {
  const std::vector<ObjectiveTerm>& terms = job_.aggregate.objectives;
  PointScore p;
  if (const auto worst = ruled_out_cost(outcomes)) {
    // Infeasible: ranked by the penalty the single-objective cost would be (Theorem 1 above
    // every run limit above every divergence, docs/jobs.md#constraints); its objectives are
    // never compared.
    p.violation = *worst;
    p.objectives.assign(terms.size(), *worst);
    return p;
  }
  std::vector<double> costs(outcomes.size());
  for (ObjectiveTerm t : terms) {
    for (size_t s = 0; s < outcomes.size(); ++s) costs[s] = term_value(outcomes[s].terms, t);
    p.objectives.push_back(aggregate_cases(costs));
  }
  return p;
}

RunExtremes TuningObjective::extremes(std::span<const RunOutcome> outcomes) {
  RunExtremes x;
  for (const RunOutcome& o : outcomes) {
    x.infeasible_fraction = std::max(x.infeasible_fraction, o.infeasible_fraction);
    x.peak_current = std::max(x.peak_current, o.peak_current);
    x.peak_tilt = std::max(x.peak_tilt, o.peak_tilt);
  }
  return x;
}

void TuningObjective::run_batch(const std::vector<Eigen::VectorXd>& unit_points) {
  const size_t n = unit_points.size(), S = cases_.size();
  candidates_.clear();
  for (const Eigen::VectorXd& u : unit_points) candidates_.push_back(candidate_at(job_.space.to_params(u)));
  outcomes_.assign(n * S, RunOutcome{});
  backend_->run(candidates_, cases_.cases(), outcomes_);
  for (size_t i = 0; i < n; ++i) {
    theorem1_rejected_ += candidates_[i].fixed_cost ? 1 : 0;
    for (const RunOutcome& o : std::span<const RunOutcome>(outcomes_.data() + i * S, S)) {
      diverged_ += o.diverged ? 1 : 0;
      failed_ += o.failed ? 1 : 0;
      if (o.simulated && !o.diverged && !o.failed && job_.constraints.any_run_limit() &&
          run_excess(job_.constraints, {o.infeasible_fraction, o.peak_current, o.peak_tilt}) > 0.0)
        ++limit_penalised_;
    }
  }
  simulations_ += static_cast<long>(n * S);
}

void TuningObjective::evaluate(const std::vector<Eigen::VectorXd>& unit_points,
                               std::vector<double>& costs) {
  run_batch(unit_points);
  const size_t S = cases_.size();
  costs.assign(unit_points.size(), 0.0);
  for (size_t i = 0; i < unit_points.size(); ++i)
    costs[i] = combine(std::span<const RunOutcome>(outcomes_.data() + i * S, S));
}

void TuningObjective::evaluate_scores(const std::vector<Eigen::VectorXd>& unit_points,
                                      std::vector<PointScore>& scores, std::vector<RunExtremes>* extremes_out) {
  run_batch(unit_points);
  const size_t S = cases_.size();
  scores.assign(unit_points.size(), PointScore{});
  if (extremes_out) extremes_out->assign(unit_points.size(), RunExtremes{});
  for (size_t i = 0; i < unit_points.size(); ++i) {
    const std::span<const RunOutcome> row(outcomes_.data() + i * S, S);
    scores[i] = score(row);
    if (extremes_out) (*extremes_out)[i] = extremes(row);
  }
}

double TuningObjective::cost_of_params(const Eigen::VectorXd& params) const {
  const Candidate c = candidate_at(params);
  std::vector<RunOutcome> row;
  for (const ScenarioCase& sc : cases_.cases()) row.push_back(run_pair(c, sc));
  return combine(row);
}

std::vector<RunSummary> TuningObjective::summaries_of_params(const Eigen::VectorXd& params) const {
  const Candidate c = candidate_at(params);
  std::vector<RunSummary> out;
  for (const ScenarioCase& sc : cases_.cases()) out.push_back(simulate_pair(c, sc));
  return out;
}

}  // namespace quadtune
