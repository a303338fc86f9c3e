#include "tuner/evaluation/thread_backend.hpp"

#include <stdexcept>
#include <vector>

#include "core/simd/lane_batch.hpp"
#include "tuner/evaluation/guarded.hpp"
#include "tuner/evaluation/lane_groups.hpp"

namespace quadtune {

namespace {

/// Up to eight px4 pairs of one scenario in the px4 lanes; on any error, each pair alone.
template <class Out>
void run_px4_task(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
                  const std::vector<std::size_t>& pairs, Out out) {
  const std::size_t S = scenarios.size();
  std::vector<px4::Px4LaneRun> runs;
  for (std::size_t k : pairs) {
    const Px4Case& c = *scenarios[k % S].px4;
    runs.push_back({&c.airframe, candidates[k / S].px4.get(), c.run.wind_ned, c.run.delay, c.run.turbulence_w20,
                    c.run.turbulence_seed});
  }
  const ScenarioCase& first = scenarios[pairs[0] % S];
  std::vector<px4::Px4Metrics> metrics;
  try {
    metrics = px4::simulate_px4_lanes(runs, first.px4->run);
  } catch (...) {
    for (std::size_t k : pairs) out(k) = run_pair(candidates[k / S], scenarios[k % S]);
    return;
  }
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const ScenarioCase& sc = scenarios[pairs[i] % S];
    out(pairs[i]) = outcome_of(px4_run_summary(metrics[i], *sc.px4, sc.setup->divergence), sc.setup->divergence);
  }
}

}  // namespace

void ThreadBackend::run(std::span<const Candidate> candidates,
                        std::span<const ScenarioCase> scenarios, std::span<RunOutcome> out) {
  if (out.size() != candidates.size() * scenarios.size())
    throw std::invalid_argument("ThreadBackend::run: out has the wrong size");
  run_range(candidates, scenarios, 0, out.size(), out);
}

void ThreadBackend::run_range(std::span<const Candidate> candidates,
                              std::span<const ScenarioCase> scenarios, std::size_t begin,
                              std::size_t end, std::span<RunOutcome> out_range) {
  const std::size_t S = scenarios.size();
  if (begin > end || end > candidates.size() * S || out_range.size() != end - begin)
    throw std::invalid_argument("ThreadBackend::run_range: the range or out has the wrong size");
  // Indexed by k as in run(); only [begin, end) is touched.
  auto out = [&](std::size_t k) -> RunOutcome& { return out_range[k - begin]; };
  if (!lanes_enabled()) {
    pool_.for_each(end - begin, [&](std::size_t i) {
      const std::size_t k = begin + i;
      out(k) = run_pair(candidates[k / S], scenarios[k % S]);
    });
    return;
  }

  // Pairs the lanes can take, grouped by setup and controller kind, eight to a task; the rest,
  // and a pair alone in its group, run one by one (tuner/evaluation/lane_groups.hpp). Optimizers
  // that evaluate one point at a time (NLopt's local methods, auto's local phase) send pairs of
  // one candidate: its cases of one scenario still share the lanes.
  std::vector<LaneKey> keys(end - begin);
  for (std::size_t k = begin; k < end; ++k) {
    const Candidate& c = candidates[k / S];
    const ScenarioCase& sc = scenarios[k % S];
    if (sc.px4) {
      // A px4 job's cases of one scenario share its carrier setup: the px4 kernel's batches.
      keys[k - begin] = {sc.setup, ControllerKind::PX4, !c.fixed_cost && c.px4 != nullptr};
      continue;
    }
    const bool lanes = !c.fixed_cost && c.controller && !lanes_unsupported(*sc.setup);
    keys[k - begin] = {sc.setup, lanes ? kind_of(*c.controller) : ControllerKind::PC, lanes};
  }
  LaneGroups groups = group_for_lanes(keys);
  std::vector<std::vector<std::size_t>>& tasks = groups.tasks;
  std::vector<std::size_t>& single = groups.alone;
  for (auto& t : tasks)
    for (std::size_t& k : t) k += begin;
  for (std::size_t& k : single) k += begin;

  pool_.for_each(tasks.size() + single.size(), [&](std::size_t t) {
    if (t >= tasks.size()) {
      const std::size_t k = single[t - tasks.size()];
      out(k) = run_pair(candidates[k / S], scenarios[k % S]);
      return;
    }
    const std::vector<std::size_t>& pairs = tasks[t];
    if (scenarios[pairs[0] % S].px4) {
      run_px4_task(candidates, scenarios, pairs, [&](std::size_t k) -> RunOutcome& { return out(k); });
      return;
    }
    LaneRun runs[kLaneWidth];
    RunSummary sums[kLaneWidth];
    for (std::size_t i = 0; i < pairs.size(); ++i)
      runs[i] = {&*candidates[pairs[i] / S].controller, &scenarios[pairs[i] % S].sample};
    const SimSetup& setup = *scenarios[pairs[0] % S].setup;
    try {
      simulate_lanes(setup, std::span<const LaneRun>(runs, pairs.size()),
                     std::span<RunSummary>(sums, pairs.size()));
    } catch (...) {
      // The scalar path, with its guard, says what went wrong run by run.
      for (std::size_t k : pairs) out(k) = run_pair(candidates[k / S], scenarios[k % S]);
      return;
    }
    for (std::size_t i = 0; i < pairs.size(); ++i) out(pairs[i]) = outcome_of(sums[i], setup.divergence);
  });
}

}  // namespace quadtune
