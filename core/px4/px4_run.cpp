#include "core/px4/px4_run.hpp"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "core/px4/px4_loop.hpp"
#include "core/simd/px4_lane_targets.hpp"

namespace quadtune::px4 {

namespace {

double esc_min_of(const Airframe& a, const CascadeSettings& s) { return s.esc_from_params ? s.esc_min : a.esc_min; }
double esc_max_of(const Airframe& a, const CascadeSettings& s) { return s.esc_from_params ? s.esc_max : a.esc_max; }

// What a run shares with the others of its batch: the schedule of its loops. Throws for what
// simulate_px4 refuses, in its order.
Px4Schedule schedule_of(const CascadeSettings& s, const RunOptions& o) {
  Px4Schedule sc;
  const int h_us = o.step_us;
  const double h = h_us * 1e-6;
  const double duration = o.duration > 0.0 ? o.duration : default_duration(o.task);
  const long delay_steps = std::lround(o.delay / h);
  if (std::fabs(delay_steps * h - o.delay) > 1e-9)
    throw SettingsError("delay = " + std::to_string(o.delay) + " s: must be a whole number of plant steps of " +
                        std::to_string(h_us) + " us");
  if (!o.rotor_drag && o.wind_ned.norm() > 0.0)
    throw SettingsError("a wind acts on the airframe only through rotor drag; turn rotor drag on or remove the wind");
  if (!o.rotor_drag && o.turbulence_w20 != 0.0)
    throw SettingsError("turbulence acts on the airframe only through rotor drag; turn rotor drag on or set "
                        "turbulence_w20 = 0");
  if (s.gyro_period_us % h_us != 0 || s.position_period_us % h_us != 0)
    throw SettingsError("the loop periods must be whole numbers of the plant step of " + std::to_string(h_us) + " us");
  sc.task = o.task;
  sc.steps = std::lround(duration / h);
  sc.h_us = h_us;
  sc.gyro_period_us = s.gyro_period_us;
  sc.rate_divider = s.rate_divider;
  sc.attitude_divider = s.attitude_divider;
  sc.position_period_us = s.position_period_us;
  sc.rate_dt_nominal = static_cast<float>(s.rate_divider * s.gyro_period_us) * 1e-6f;
  sc.inverse_dt = 1.f / clampf(static_cast<float>(s.gyro_period_us) * 1e-6f, 0.00002f, 0.02f);
  sc.rotor_drag = o.rotor_drag;
  sc.quantize_esc = o.quantize_esc;
  sc.divergence_radius = o.divergence_radius;
  TaskStart start = task_start(o.task);
  if (o.start_at_setpoint) {
    const Setpoint first = task_setpoint(o.task, 0.0);
    start.position = first.position;
    start.yaw = first.yaw;
  }
  for (int i = 0; i < 3; ++i) sc.p0[i] = start.position[i];
  sc.q0[0] = std::cos(start.yaw / 2.0);
  sc.q0[3] = std::sin(start.yaw / 2.0);
  return sc;
}

// What differs per run: the airframe, its wind, gusts and delay, the cascade and its trim.
Px4LanePlan plan_of(const Airframe& a, const CascadeSettings& s, const RunOptions& o) {
  Px4LanePlan p;
  p.mass = a.mass;
  p.inertia[0] = a.Ixx;
  p.inertia[1] = a.Iyy;
  p.inertia[2] = a.Izz;
  p.k_T = a.k_T;
  p.k_m = a.k_m;
  p.c_d = a.c_d;
  p.c_r = a.c_r;
  p.K_t = a.K_t;
  p.R_a = a.R_a;
  p.tau_up = a.tau_up;
  p.tau_down = a.tau_down;
  p.omega_max = a.omega_max;
  for (std::size_t r = 0; r < 4; ++r) {
    for (int k = 0; k < 3; ++k) p.rotor_position[r][k] = a.rotors[r].position[k];
    p.spin[r] = a.rotors[r].spin;
  }
  for (int k = 0; k < 3; ++k) p.wind[k] = o.wind_ned[k];
  if (o.turbulence_w20 != 0.0) {
    // The paper model's rules (docs/model.md#dryden-turbulence) in its z-up frame, here north-
    // west-up: the airspeed is the constant wind's, u lies along its horizontal direction (north
    // in a calm), and the height is the task's start, where a tuning flight stays.
    DrydenOptions d;
    d.key = "turbulence";
    d.w20 = o.turbulence_w20;
    d.altitude = std::fmax(-task_start(o.task).position[2], d.altitude_floor);
    d.airspeed = o.wind_ned.norm();
    if (o.wind_ned.x() != 0.0 || o.wind_ned.y() != 0.0) d.heading = std::atan2(-o.wind_ned.y(), o.wind_ned.x());
    d.dt = o.step_us * 1e-6;
    d.seed = o.turbulence_seed;
    if (auto e = d.validate()) throw SettingsError(*e);
    p.turbulence_w20 = d.w20;
    p.turbulence_altitude = d.altitude;
    p.turbulence_airspeed = d.airspeed;
    p.turbulence_heading = d.heading;
    p.turbulence_seed = d.seed;
  }
  p.delay_steps = std::lround(o.delay / (o.step_us * 1e-6));

  const Trim trim = trim_of(a, s);
  float hover = s.thr_hover_param;
  const bool use_trim = o.hover == HoverThrust::trim || (o.hover == HoverThrust::automatic && s.use_hover_estimate);
  if (use_trim) hover = static_cast<float>(trim.hover_thrust);
  hover = clampf(hover, 0.05f, 0.9f);
  p.hover = hover;
  p.trim_actuator = static_cast<float>(trim.actuator);
  p.trim_rotor_speed = trim.rotor_speed;
  p.trim_hover_thrust = trim.hover_thrust;

  p.rate = s.rate;
  p.attitude = s.attitude;
  p.position = s.position;
  p.position.hover_thrust = hover;
  p.gyro_hz = s.gyro_hz;
  p.gyro_cutoff_hz = s.gyro_cutoff_hz;
  p.dgyro_cutoff_hz = s.dgyro_cutoff_hz;
  p.thr_mdl_fac = s.thr_mdl_fac;
  p.esc_min = static_cast<float>(esc_min_of(a, s));
  p.esc_max = static_cast<float>(esc_max_of(a, s));
  ControlAllocator alloc(s.rotors, s.ca_method);
  alloc.set_previous({p.trim_actuator, p.trim_actuator, p.trim_actuator, p.trim_actuator});
  p.allocation = alloc.allocation();
  return p;
}

// The metrics of one run from its integrals and its end.
Px4Metrics finish(const Px4Raw& raw, const Px4LanePlan& p, Task task) {
  Px4Metrics r;
  r.hover_thrust = p.hover;
  r.hover_thrust_trim = static_cast<float>(p.trim_hover_thrust);
  r.hover_rotor_speed = p.trim_rotor_speed;
  r.pos_max = raw.pos_max;
  r.t_settle_5cm = raw.t_settle;
  r.pos_update_failed = raw.pos_update_failed;
  r.peak_current = raw.peak_current;
  if (raw.diverged) {
    r.diverged = true;
    r.t_div = raw.t_div;
  }
  const double T = raw.T_flown;
  r.T_flown = T;
  r.peak_tilt = std::acos(std::fmax(raw.min_cos_tilt, -1.0));
  if (T > 0.0) {
    r.pos_rms = std::sqrt(raw.m[0] / T);
    r.J_track = raw.m[1] / T;
    r.att_rms_deg = 180.0 / M_PI * std::sqrt(raw.m[2] / T);
    r.P_wrench_mean = raw.m[3] / T;
    r.P_wrench_rms = std::sqrt(raw.m[4] / T);
    r.P_shaft_mean = raw.m[5] / T;
    r.P_copper_mean = raw.m[6] / T;
  }
  r.P_elec_mean = r.P_shaft_mean + r.P_copper_mean;
  r.L = r.J_track + r.P_wrench_rms + r.P_copper_mean;
  if (task == Task::step) r.step_overshoot = raw.any_after_step ? std::fmax(0.0, raw.x_max - 1.0) : 0.0;
  r.alloc_saturated_frac =
      raw.n_alloc > 0 ? static_cast<double>(raw.n_sat) / static_cast<double>(raw.n_alloc) : 0.0;
  r.final_position = {raw.p[0], raw.p[1], raw.p[2]};
  r.final_velocity = {raw.v[0], raw.v[1], raw.v[2]};
  r.final_omega = {raw.w[0], raw.w[1], raw.w[2]};
  r.final_q = {raw.q[0], raw.q[1], raw.q[2], raw.q[3]};
  r.final_rotor_speed = {raw.rotor[0], raw.rotor[1], raw.rotor[2], raw.rotor[3]};
  return r;
}

}  // namespace

void task_setpoint_numbers(Task task, double t, SetpointNumbers& out) {
  const Setpoint sp = task_setpoint(task, t);
  for (int i = 0; i < 3; ++i) {
    out.position[i] = sp.position[i];
    out.velocity[i] = sp.velocity[i];
    out.acceleration[i] = sp.acceleration[i];
  }
  out.yaw = sp.yaw;
  out.yaw_rate = sp.yaw_rate;
}

void task_reference_numbers(Task task, double t, double out[3]) {
  const Eigen::Vector3d r = task_reference(task, t);
  for (int i = 0; i < 3; ++i) out[i] = r[i];
}

Trim trim_of(const Airframe& a, const CascadeSettings& s) {
  Trim t;
  t.rotor_speed = std::sqrt(a.mass * px4_gravity / (4.0 * a.k_T));
  const double lo = esc_min_of(a, s), hi = esc_max_of(a, s);
  t.command = (t.rotor_speed - lo) / (hi - lo);
  const double f = s.thr_mdl_fac;
  t.actuator = (f > kFltEpsilon && f <= 1.0) ? f * t.command * t.command + (1.0 - f) * t.command : t.command;
  const ControlAllocator alloc(s.rotors, s.ca_method);
  t.hover_thrust = static_cast<float>(t.actuator / alloc.thrust_per_actuator());
  return t;
}

Px4Metrics simulate_px4(const Airframe& a, const CascadeSettings& s, const RunOptions& o,
                        const std::function<void(const Px4Sample&)>& sink, int sink_every) {
  const Px4Schedule sc = schedule_of(s, o);
  const Px4LanePlan plan = plan_of(a, s, o);
  const Px4LanePlan* plans[1] = {&plan};
  Px4Raw raw;
  loop::run<float, double>(sc, plans, 1, &raw, sink ? &sink : nullptr, sink_every);
  return finish(raw, plan, o.task);
}

std::vector<Px4Metrics> simulate_px4_lanes(std::span<const Px4LaneRun> runs, const RunOptions& shared) {
  if (runs.empty() || runs.size() > static_cast<std::size_t>(kPx4LaneWidth))
    throw SettingsError("simulate_px4_lanes: " + std::to_string(runs.size()) + " runs: expected 1 to " +
                        std::to_string(kPx4LaneWidth));
  Px4Schedule sc;
  std::vector<Px4LanePlan> plans(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string which = "runs[" + std::to_string(i) + "]: ";
    const Px4LaneRun& run = runs[i];
    if (!run.airframe || !run.settings) throw SettingsError(which + "needs an airframe and settings");
    RunOptions o = shared;
    o.wind_ned = run.wind_ned;
    o.delay = run.delay;
    o.turbulence_w20 = run.turbulence_w20;
    o.turbulence_seed = run.turbulence_seed;
    Px4Schedule mine;
    try {
      mine = schedule_of(*run.settings, o);
      plans[i] = plan_of(*run.airframe, *run.settings, o);
    } catch (const SettingsError& e) {
      throw SettingsError(which + e.what());
    }
    if (i == 0) {
      sc = mine;
    } else if (mine.gyro_period_us != sc.gyro_period_us || mine.rate_divider != sc.rate_divider ||
               mine.attitude_divider != sc.attitude_divider || mine.position_period_us != sc.position_period_us) {
      throw SettingsError(which + "its loop periods (gyro " + std::to_string(mine.gyro_period_us) + " us, rate / " +
                          std::to_string(mine.rate_divider) + ", attitude / " + std::to_string(mine.attitude_divider) +
                          ", position " + std::to_string(mine.position_period_us) +
                          " us) differ from runs[0]'s; a lane batch shares its loop schedule, so run it in another batch");
    }
  }
  std::vector<const Px4LanePlan*> pointers(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) pointers[i] = &plans[i];
  std::vector<Px4Raw> raw(runs.size());
  px4_lane_kernel()(sc, pointers.data(), static_cast<int>(runs.size()), raw.data());
  std::vector<Px4Metrics> out;
  out.reserve(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) out.push_back(finish(raw[i], plans[i], shared.task));
  return out;
}

}  // namespace quadtune::px4
