#pragma once
// The reference at every solver stage of a fixed-step run, sampled once and shared
// (docs/model.md#simulations-in-lanes). Every run of a setup evaluates the same reference at the
// same stage times, so a tuning job samples it once per scenario when it builds its cases
// (tuner/evaluation/case_set.cpp) and every run of that scenario — each candidate, each draw, each lane
// batch — reads it from here instead of searching the piecewise polynomials at every stage.
// The stage times are those the integrator itself computes: the table is filled by running
// bs3_step / rk4_step on a one-element probe that records the times it is called at, so a
// lookup returns exactly what TaskReference::at would for the same double.
#include <memory>
#include <vector>

#include "trajgen/reference.hpp"

namespace quadtune {

struct SimSetup;

class StageReferences {
 public:
  /// The table for `setup` (BS3 or RK4; nullptr for DP45, whose stages adapt per run), with
  /// the setup's feed-forward applied (what ClosedLoop::reference returns).
  static std::shared_ptr<const StageReferences> sample(const SimSetup& setup);

  /// The reference at the grid time t_k = k h.
  [[nodiscard]] const Reference& grid(long k) const noexcept {
    return refs_[static_cast<std::size_t>(k * per_step_)];
  }
  /// At the j-th derivative call of step k's integrator step after the grid stage (j >= 0).
  [[nodiscard]] const Reference& stage(long k, int j) const noexcept {
    return refs_[static_cast<std::size_t>(k * per_step_ + 1 + j)];
  }
  /// Whether this table was sampled for a run like `setup`'s (same reference, step, method,
  /// feed-forward); a run whose setup it does not fit evaluates the reference itself.
  [[nodiscard]] bool fits(const SimSetup& setup) const noexcept;

  /// The table a run of `setup` reads: the setup's own when it has one that fits (a
  /// fixed-step method), else null (the run evaluates the reference at each stage).
  [[nodiscard]] static const StageReferences* for_run(const SimSetup& setup) noexcept;

 private:
  StageReferences() = default;
  std::vector<Reference> refs_;  // per step: the grid stage, then the integrator's stages
  long per_step_ = 0;
  long steps_ = 0;
  const void* reference_ = nullptr;
  double step_ = 0.0;
  int method_ = 0;
  int feedforward_ = 0;
};

}  // namespace quadtune
