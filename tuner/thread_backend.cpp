#include "tuner/thread_backend.hpp"

#include <stdexcept>

namespace quadtune {

void ThreadBackend::run(std::span<const Candidate> candidates,
                        std::span<const ScenarioCase> scenarios, std::span<RunOutcome> out) {
  const std::size_t S = scenarios.size();
  if (out.size() != candidates.size() * S)
    throw std::invalid_argument("ThreadBackend::run: out has the wrong size");
  pool_.for_each(out.size(), [&](std::size_t k) { out[k] = run_pair(candidates[k / S], scenarios[k % S]); });
}

}  // namespace quadtune
