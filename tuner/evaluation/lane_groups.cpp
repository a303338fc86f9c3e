#include "tuner/evaluation/lane_groups.hpp"

#include <algorithm>

#include "core/simd/lane_batch.hpp"

namespace quadtune {

LaneGroups group_for_lanes(std::span<const LaneKey> runs) {
  constexpr auto width = static_cast<std::size_t>(kLaneWidth);
  // Per (setup, kind) the task it is filling. Few groups per batch (the job's scenarios):
  // a linear search beats a map.
  struct Open {
    const SimSetup* setup;
    ControllerKind kind;
    std::size_t task;
  };
  std::vector<Open> open;
  std::vector<std::vector<std::size_t>> tasks;  // in the order they were opened
  std::vector<std::size_t> alone;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const LaneKey& r = runs[i];
    if (!r.lanes) {
      alone.push_back(i);
      continue;
    }
    auto it = std::find_if(open.begin(), open.end(),
                           [&](const Open& g) { return g.setup == r.setup && g.kind == r.kind; });
    if (it == open.end()) {
      open.push_back({r.setup, r.kind, tasks.size()});
      tasks.emplace_back();
      it = open.end() - 1;
    } else if (tasks[it->task].size() == width) {
      it->task = tasks.size();
      tasks.emplace_back();
    }
    tasks[it->task].push_back(i);
  }
  // Tasks are opened at their first index, so they are in its order already.
  LaneGroups out;
  for (std::vector<std::size_t>& t : tasks) {
    if (t.size() == 1) alone.push_back(t.front());
    else out.tasks.push_back(std::move(t));
  }
  std::sort(alone.begin(), alone.end());
  out.alone = std::move(alone);
  return out;
}

}  // namespace quadtune
