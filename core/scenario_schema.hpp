#pragma once
// The schemas of the Scenario tables a job file writes (core/schema.hpp): [task],
// [simulation] and one [[scenarios]] entry. Keys that need more than a scalar (waypoints,
// wind, seeds, the profile that sets other keys) are Custom fields: listed and documented
// here, read by hand in tuner/job.cpp.
#include "core/scenario.hpp"
#include "core/schema.hpp"

namespace quadtune {

/// [task]: the reference.
[[nodiscard]] const schema::Schema<Scenario>& task_schema();
/// [simulation]: integrator, step, DP45 tolerances and the divergence rule.
[[nodiscard]] const schema::Schema<Scenario>& simulation_schema();
/// One [[scenarios]] entry: the plant preset, its switches, sensors, actuators, weight, seeds.
[[nodiscard]] const schema::Schema<Scenario>& scenario_entry_schema();

}  // namespace quadtune
