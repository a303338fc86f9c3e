#include "tuner/evaluation/simulation_backend.hpp"

#include <stdexcept>

#include "tuner/evaluation/guarded.hpp"

namespace quadtune {

SimulationBackend::~SimulationBackend() = default;

RunOutcome outcome_of(const RunSummary& r, const DivergenceOptions& divergence) {
  RunOutcome o;
  const Guarded g = guarded(
      [&] {
        o.diverged = r.diverged;
        o.simulated = true;
        o.infeasible_fraction =
            r.samples > 0 ? static_cast<double>(r.infeasible_samples) / static_cast<double>(r.samples) : 0.0;
        o.peak_current = r.peak_current;
        o.peak_tilt = r.peak_tilt;
        if (!r.diverged) o.terms = r.terms;
        return r.objective;
      },
      failure_penalty(divergence));
  o.cost = g.cost;
  o.failed = g.failure != Guarded::None;
  if (o.failed) o.terms = {};
  return o;
}

RunOutcome run_pair(const Candidate& candidate, const ScenarioCase& scenario) {
  RunOutcome o;
  if (candidate.fixed_cost) {
    o.cost = *candidate.fixed_cost;
    return o;
  }
  const bool usable = scenario.px4 ? candidate.px4 != nullptr : candidate.controller.has_value();
  if (!usable) {
    o.cost = failure_penalty(scenario.setup->divergence);
    o.failed = true;
    return o;
  }
  // The simulation itself may throw; the summary's own guard then never runs.
  std::optional<RunSummary> r;
  const Guarded g = guarded(
      [&] {
        r = scenario.px4 ? run_px4_case(*candidate.px4, *scenario.px4, scenario.setup->divergence)
                         : simulate(*scenario.setup, scenario.sample, *candidate.controller);
        return 0.0;
      },
      failure_penalty(scenario.setup->divergence));
  if (g.failure != Guarded::None || !r) {
    o.cost = g.cost;
    o.failed = true;
    return o;
  }
  return outcome_of(*r, scenario.setup->divergence);
}

RunSummary simulate_pair(const Candidate& candidate, const ScenarioCase& scenario, SampleSink* sink) {
  if (scenario.px4) {
    if (!candidate.px4) throw std::invalid_argument(candidate.error.empty() ? "not a px4 candidate" : candidate.error);
    return run_px4_case(*candidate.px4, *scenario.px4, scenario.setup->divergence);
  }
  if (!candidate.controller) throw std::invalid_argument(candidate.error);
  return simulate(*scenario.setup, scenario.sample, *candidate.controller, sink);
}

}  // namespace quadtune
