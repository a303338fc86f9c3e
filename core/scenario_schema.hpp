#pragma once
// The schemas of the Scenario tables a job file writes (core/schema.hpp): [task],
// [simulation] and one [[scenarios]] entry; together with the [vehicle], [controller.options]
// and [cost] schemas they are Scenario::validate(), and the fields marked `json` are
// scenario_to_json's record. Keys that need more than a scalar (waypoints, seeds, the
// profile that sets other keys) are Custom fields: listed and documented here, read by hand
// in tuner/jobs/job.cpp.
#include "core/scenario.hpp"
#include "core/schema.hpp"

namespace quadtune {

/// [task]: the reference.
[[nodiscard]] const schema::Schema<Scenario>& task_schema();
/// [simulation]: integrator, step, DP45 tolerances and the divergence rule.
[[nodiscard]] const schema::Schema<Scenario>& simulation_schema();
/// One [[scenarios]] entry: the plant preset, its switches, sensors, actuators, weight, seeds.
[[nodiscard]] const schema::Schema<Scenario>& scenario_entry_schema();

/// What is wrong with a scenario and in which job-file table its key lives ("task",
/// "vehicle", "controller.options", "cost", "simulation", "scenarios"), so each front end can
/// name it as its user wrote it: `scenarios[2].noise_variance` in a job, `--step` on the
/// command line. `violation.message` names the table's key path (`simulation.step = 0: ...`).
struct ScenarioViolation {
  std::string section;
  schema::Violation violation;
};

/// The first violation of Scenario::validate(); nullopt when the scenario is valid.
[[nodiscard]] std::optional<ScenarioViolation> scenario_violation(const Scenario& s);

}  // namespace quadtune
