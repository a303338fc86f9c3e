#include "core/enums.hpp"

namespace quadtune {

// Where a name function already exists in the enum's own module (trajgen, the scenario, the
// controllers), the table takes the name from it, so each name is spelled once.

const EnumTable<TaskKind>& task_kind_table() {
  static const EnumTable<TaskKind> t({
      {TaskKind::P2P, task_kind_name(TaskKind::P2P), "point to point, five set points, Ts = 25 s"},
      {TaskKind::Helix, task_kind_name(TaskKind::Helix), "helix, hover, landing, Ts = 30 s"},
  });
  return t;
}

const EnumTable<TrajMode>& traj_mode_table() {
  static const EnumTable<TrajMode> t({
      {TrajMode::NT, traj_mode_name(TrajMode::NT), "raw set points (steps)"},
      {TrajMode::T, traj_mode_name(TrajMode::T), "quintic trajectory design"},
  });
  return t;
}

const EnumTable<YawMode>& yaw_mode_table() {
  static const EnumTable<YawMode> t({
      {YawMode::Shaped, yaw_mode_name(YawMode::Shaped), "psi shaped by quintics like the positions"},
      {YawMode::Steps, yaw_mode_name(YawMode::Steps), "psi keeps the task's steps"},
  });
  return t;
}

const EnumTable<Profile>& profile_table() {
  static const EnumTable<Profile> t({
      {Profile::Default, profile_name(Profile::Default), "yaw shaped, feed-forward full"},
      {Profile::Paper, profile_name(Profile::Paper),
       "yaw steps; feed-forward none on p2p, full on the helix"},
  });
  return t;
}

const EnumTable<FeedForward>& feedforward_table() {
  static const EnumTable<FeedForward> t({
      {FeedForward::Full, feedforward_name(FeedForward::Full),
       "the reference's velocity, acceleration and yaw rates"},
      {FeedForward::None, feedforward_name(FeedForward::None), "position and yaw only"},
  });
  return t;
}

const EnumTable<ActuatorMode>& actuator_table() {
  static const EnumTable<ActuatorMode> t({
      {ActuatorMode::Ideal, actuator_name(ActuatorMode::Ideal), "the plant receives the commanded wrench"},
      {ActuatorMode::Clipped, actuator_name(ActuatorMode::Clipped),
       "rotor speeds clipped to [0, w_max]"},
  });
  return t;
}

const EnumTable<RotorLagState>& rotor_lag_state_table() {
  static const EnumTable<RotorLagState> t({
      {RotorLagState::SquaredSpeed, "squared_speed",
       "d(w^2)/dt = (w_cmd^2 - w^2) / rotor_time_constant: the wrench lags linearly"},
      {RotorLagState::Speed, "speed",
       "dw/dt = (w_cmd - w) / tau, tau = rotor_time_constant speeding up, "
       "rotor_time_constant_down slowing down"},
  });
  return t;
}

const EnumTable<IntegratorMethod>& integrator_table() {
  static const EnumTable<IntegratorMethod> t(
      {
          {IntegratorMethod::BS3, "bs3", "Bogacki-Shampine 3(2), fixed step"},
          {IntegratorMethod::RK4, "rk4", "classic Runge-Kutta 4, fixed step"},
          {IntegratorMethod::DP45, "dp45", "Dormand-Prince 5(4), adaptive, dense output on the grid"},
      },
      {{"ode3", IntegratorMethod::BS3}, {"dopri5", IntegratorMethod::DP45}});
  return t;
}

const EnumTable<ElectricalTerm>& electrical_term_table() {
  static const EnumTable<ElectricalTerm> t({
      {ElectricalTerm::Absolute, "absolute", "(1/Ts) int Pe dt, the paper's term"},
      {ElectricalTerm::AboveHover, "above_hover", "(1/Ts) int (Pe - Pe_hover) dt"},
  });
  return t;
}

const EnumTable<Objective>& objective_table() {
  static const EnumTable<Objective> t({
      {Objective::L, "L", "the cost index at the end of the run (eq. 54)"},
      {Objective::L_rms, "L_rms", "RMS of the running index L(t) over the run"},
  });
  return t;
}

const EnumTable<PlantCase>& plant_case_table() {
  static const EnumTable<PlantCase> t({
      {PlantCase::Nominal, plant_case_name(PlantCase::Nominal), "plant = controller model, no disturbance"},
      {PlantCase::Perturbed, plant_case_name(PlantCase::Perturbed),
       "heavier vehicle, noise, drag and gyroscopic torque"},
  });
  return t;
}

const EnumTable<ControllerKind>& controller_kind_table() {
  static const EnumTable<ControllerKind> t = [] {
    std::vector<EnumTable<ControllerKind>::Entry> e;
    for (ControllerKind k : kAllControllerKinds)
      e.push_back({k, controller_kind_name(k), controller_kind_description(k)});
    e.push_back({ControllerKind::PX4, controller_kind_name(ControllerKind::PX4),
                 controller_kind_description(ControllerKind::PX4)});
    return EnumTable<ControllerKind>(std::move(e));
  }();
  return t;
}

}  // namespace quadtune
