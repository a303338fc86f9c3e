#pragma once
// Which runs of a batch share the SIMD lanes (docs/model.md#simulations-in-lanes): the one
// grouping the tuning back-end (ThreadBackend) and the held-out validation (ValidationPlan)
// both use. Which runs share a lane task changes no result (each lane is its scalar run, bit
// for bit); the rules only decide how full the tasks are, and so how long a batch takes:
//
// - runs of one setup (by pointer) and one controller kind may share a task; others never;
// - a group's runs fill its tasks in index order, up to kLaneWidth (core/simd/lane_batch.hpp)
//   to a task: a run joins the group's last task, or opens a new one when that is full;
// - a task left with one run gives it back to run alone: one run in lanes costs more than the
//   scalar run (1.4x with AVX-512, bench/results/lanes.md#one-run-at-a-time);
// - a run that may not use the lanes (its setup is refused by lanes_unsupported, the lanes are
//   off, a candidate without a controller) runs alone.
#include <cstddef>
#include <span>
#include <vector>

#include "core/controllers/controller_kind.hpp"

namespace quadtune {

struct SimSetup;

/// What the grouping reads of one run.
struct LaneKey {
  const SimSetup* setup = nullptr;  ///< compared by address: runs of one setup share it
  ControllerKind kind = ControllerKind::PC;
  bool lanes = false;               ///< whether the run may use the lanes at all
};

struct LaneGroups {
  /// Each of 2..kLaneWidth indices into the keys, ascending; the tasks in the order of their
  /// first index.
  std::vector<std::vector<std::size_t>> tasks;
  /// The indices that run on the scalar path, ascending.
  std::vector<std::size_t> alone;
};

/// Groups runs[0..n) by the rules above; every index is in exactly one task or in `alone`.
[[nodiscard]] LaneGroups group_for_lanes(std::span<const LaneKey> runs);

}  // namespace quadtune
