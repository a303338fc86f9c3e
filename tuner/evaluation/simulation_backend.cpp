#include "tuner/evaluation/simulation_backend.hpp"

#include "tuner/evaluation/guarded.hpp"

namespace quadtune {

SimulationBackend::~SimulationBackend() = default;

RunOutcome run_pair(const Candidate& candidate, const ScenarioCase& scenario) {
  RunOutcome o;
  if (candidate.fixed_cost) {
    o.cost = *candidate.fixed_cost;
    return o;
  }
  if (!candidate.controller) {
    o.cost = failure_penalty(scenario.setup->divergence);
    o.failed = true;
    return o;
  }
  const Guarded g = guarded(
      [&] {
        const RunSummary r = simulate(*scenario.setup, scenario.sample, *candidate.controller);
        o.diverged = r.diverged;
        o.simulated = true;
        o.infeasible_fraction =
            r.samples > 0 ? static_cast<double>(r.infeasible_samples) / static_cast<double>(r.samples) : 0.0;
        o.peak_current = r.peak_current;
        o.peak_tilt = r.peak_tilt;
        return r.objective;
      },
      failure_penalty(scenario.setup->divergence));
  o.cost = g.cost;
  o.failed = g.failure != Guarded::None;
  return o;
}

}  // namespace quadtune
