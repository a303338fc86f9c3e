#pragma once
// The shared-memory back-end of the evaluation seam: every (candidate, case) pair is one TBB
// task on this process's threads.
#include "tuner/simulation_backend.hpp"
#include "tuner/thread_pool.hpp"

namespace quadtune {

class ThreadBackend final : public SimulationBackend {
 public:
  /// threads = 0: all cores.
  explicit ThreadBackend(int threads = 0) : pool_(threads) {}

  void run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
           std::span<RunOutcome> out) override;
  [[nodiscard]] int threads() const override { return pool_.threads(); }
  [[nodiscard]] const char* name() const override { return "threads"; }

 private:
  ThreadPool pool_;
};

}  // namespace quadtune
