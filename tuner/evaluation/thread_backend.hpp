#pragma once
// The shared-memory back-end of the evaluation seam: every (candidate, case) pair is one TBB
// task on this process's threads.
#include "tuner/evaluation/simulation_backend.hpp"
#include "tuner/evaluation/thread_pool.hpp"

namespace quadtune {

class ThreadBackend final : public SimulationBackend {
 public:
  /// threads = 0: all cores.
  explicit ThreadBackend(int threads = 0) : pool_(threads) {}

  void run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
           std::span<RunOutcome> out) override;
  /// The pairs k in [begin, end) of the same batch (k = candidate * S + case), written to
  /// out[k - begin]: one chunk of a batch, as the MPI back-end hands them out. Gives each pair
  /// the outcome run() gives it.
  void run_range(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
                 std::size_t begin, std::size_t end, std::span<RunOutcome> out);
  [[nodiscard]] int threads() const override { return pool_.threads(); }
  [[nodiscard]] const char* name() const override { return "threads"; }

 private:
  ThreadPool pool_;
};

}  // namespace quadtune
