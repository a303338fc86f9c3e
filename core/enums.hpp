#pragma once
// The EnumTable (core/enum_table.hpp) of every enum a job file or a flag names. The job
// reader, the scenario flags and docs/jobs.md all take names, parse and "expected ..." text
// from here; one case rule for all (ASCII case ignored, canonical spelling written).
#include "core/controllers/controller_kind.hpp"
#include "core/cost.hpp"
#include "core/enum_table.hpp"
#include "core/integrators/integrator.hpp"
#include "core/rotor_mixer.hpp"
#include "core/scenario.hpp"
#include "trajgen/task.hpp"

namespace quadtune {

[[nodiscard]] const EnumTable<TaskKind>& task_kind_table();
[[nodiscard]] const EnumTable<TrajMode>& traj_mode_table();
[[nodiscard]] const EnumTable<YawMode>& yaw_mode_table();
[[nodiscard]] const EnumTable<Profile>& profile_table();
[[nodiscard]] const EnumTable<FeedForward>& feedforward_table();
[[nodiscard]] const EnumTable<ActuatorMode>& actuator_table();
[[nodiscard]] const EnumTable<RotorLagState>& rotor_lag_state_table();
[[nodiscard]] const EnumTable<IntegratorMethod>& integrator_table();
[[nodiscard]] const EnumTable<ElectricalTerm>& electrical_term_table();
[[nodiscard]] const EnumTable<Objective>& objective_table();
[[nodiscard]] const EnumTable<PlantCase>& plant_case_table();
[[nodiscard]] const EnumTable<ControllerKind>& controller_kind_table();

}  // namespace quadtune
