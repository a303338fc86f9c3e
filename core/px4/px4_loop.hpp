#pragma once
// The px4 closed loop, written once for any number of lanes (docs/px4.md#one-run,
// docs/model.md#simulations-in-lanes): the cascade in F (float for one run, Lanes<W, float>
// for W), the airframe plant and the metrics in D (double, or Lanes<W, double>), integrated by
// RK4 with the motor commands held over each step. simulate_px4() is W = 1 of it; the lane
// kernels (core/simd/px4_lane_kernel.hpp) instantiate it per instruction set.
//
// What a batch shares is what decides the loop's schedule: the task, the duration, the plant
// step, the loop periods and the switches (rotor drag, ESC quantisation), so which loops run at
// an instant is a plain if. Everything else may differ per lane (airframe, wind, gusts, delay,
// every PX4 parameter), and a data-dependent branch is a select() of both sides.
//
// The scalar preparation (validation, trim, the allocator's matrices) and the scoring of the
// integrals are done once per run by px4_run.cpp, outside this loop: a per-target kernel
// reads its inputs as plain numbers and calls only out-of-line functions for the task.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "core/dryden_turbulence.hpp"
#include "core/px4/attitude_control.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/control_allocation.hpp"
#include "core/px4/gyro_filter.hpp"
#include "core/px4/position_control.hpp"
#include "core/px4/px4_run.hpp"
#include "core/px4/rate_control.hpp"

namespace quadtune::px4 {

/// What every run of a batch shares (prepared by px4_run.cpp).
struct Px4Schedule {
  Task task = Task::step;
  long steps = 0;
  int h_us = 500;
  int gyro_period_us = 2500, rate_divider = 1, attitude_divider = 2, position_period_us = 10000;
  float rate_dt_nominal = 0.f;  ///< [s] the rate loop's period
  float inverse_dt = 0.f;       ///< [1/s] the gyro filters' sample rate
  bool rotor_drag = true, quantize_esc = false;
  double divergence_radius = 5.0;
  double p0[3] = {0.0, 0.0, 0.0};       ///< initial position, NED [m]
  double q0[4] = {1.0, 0.0, 0.0, 0.0};  ///< initial attitude (w, x, y, z)
};

/// One run's numbers, prepared by scalar code: lane i of a batch is gathered from these.
struct Px4LanePlan {
  // Airframe.
  double mass = 0.0, inertia[3] = {}, k_T = 0.0, k_m = 0.0, c_d = 0.0, c_r = 0.0, K_t = 0.0, R_a = 0.0;
  double tau_up = 0.0, tau_down = 0.0, omega_max = 0.0;
  double rotor_position[4][3] = {}, spin[4] = {};
  double wind[3] = {};
  /// Dryden gusts on top of the wind: the model's parameters in its own frame (z up, north-west-
  /// up here), prepared by px4_run.cpp; w20 = 0 flies no gust at all.
  double turbulence_w20 = 0.0, turbulence_altitude = 10.0, turbulence_airspeed = 0.0, turbulence_heading = 0.0;
  std::uint64_t turbulence_seed = 1;
  long delay_steps = 0;
  // Cascade.
  RateGains rate;
  AttitudeGains attitude;
  PositionGains position;  ///< hover_thrust set
  float gyro_hz = 0.f, gyro_cutoff_hz = 0.f, dgyro_cutoff_hz = 0.f;
  float thr_mdl_fac = 0.f, esc_min = 0.f, esc_max = 0.f;
  float hover = 0.f;       ///< the hover thrust the run uses
  float trim_actuator = 0.f;
  double trim_rotor_speed = 0.0;
  double trim_hover_thrust = 0.0;  ///< the true vehicle's (reported)
  AllocationOf<float> allocation;  ///< previous actuators set to the trim
};

/// What the loop hands back for one run; px4_run.cpp scores it (finish_px4_run).
struct Px4Raw {
  double m[7] = {};  ///< integrals: |e|^2, t |e|, phi^2, P_wrench, P_wrench^2, P_shaft, P_copper
  double T_flown = 0.0, pos_max = 0.0, t_settle = 0.0, x_max = -1e300;
  double min_cos_tilt = 1.0, peak_current = 0.0;
  bool any_after_step = false, diverged = false;
  double t_div = 0.0;
  long n_alloc = 0, n_sat = 0;
  int pos_update_failed = 0;
  double p[3] = {}, v[3] = {}, w[3] = {}, q[4] = {}, rotor[4] = {};
};

/// The task's setpoint and reference as plain numbers (out of line, in px4_run.cpp, so that a
/// kernel compiled for another instruction set shares no code with the rest).
struct SetpointNumbers {
  double position[3], velocity[3], acceleration[3], yaw, yaw_rate;
};
void task_setpoint_numbers(Task task, double t, SetpointNumbers& out);
void task_reference_numbers(Task task, double t, double out[3]);

namespace loop {

// The plant state and the metric integrals, one flat array, integrated together so that every
// RK4 stage scores the error it flies.
inline constexpr int kP = 0, kV = 3, kW = 6, kQ = 9 /* w, x, y, z */, kRotor = 13, kM = 17, kN = 24;
template <class D>
using State = std::array<D, kN>;

// The state the loops see (position, velocity, rates, attitude), in a ring for the delay.
inline constexpr int kSeen = 13;
template <class D>
using Seen = std::array<D, kSeen>;

template <class D>
struct AirframeOf {
  D mass, inertia[3], k_T, k_m, c_d, c_r, K_t, R_a, tau_up, tau_down, omega_max;
  D rotor_position[4][3], spin[4], wind[3];
};

// What the plant holds over a step.
template <class D>
struct Held {
  D command[4], tau[4];
  D q_sp[4];  // the newest attitude setpoint (w, x, y, z), for the attitude error
};

/// Lane i (or the one number) of dst set to v.
template <class T, class S>
inline void put(T& dst, int i, S v) {
  quadtune::set_lane(dst, i, v);
}
template <class F>
inline void put(Vec3<F>& dst, int i, const V3& v) {
  put(dst.x, i, v.x);
  put(dst.y, i, v.y);
  put(dst.z, i, v.z);
}

template <class F>
inline void gather(RateGainsOf<F>& g, int i, const RateGains& one) {
  put(g.p, i, one.p);
  put(g.i, i, one.i);
  put(g.d, i, one.d);
  put(g.ff, i, one.ff);
  put(g.integrator_limit, i, one.integrator_limit);
  put(g.yaw_torque_cutoff_hz, i, one.yaw_torque_cutoff_hz);
}
template <class F>
inline void gather(AttitudeGainsOf<F>& g, int i, const AttitudeGains& one) {
  put(g.p, i, one.p);
  put(g.yaw_weight, i, one.yaw_weight);
  put(g.rate_max, i, one.rate_max);
}
template <class F>
inline void gather(PositionGainsOf<F>& g, int i, const PositionGains& one) {
  put(g.pos_p, i, one.pos_p);
  put(g.vel_p, i, one.vel_p);
  put(g.vel_i, i, one.vel_i);
  put(g.vel_d, i, one.vel_d);
  put(g.vel_max_xy, i, one.vel_max_xy);
  put(g.vel_max_up, i, one.vel_max_up);
  put(g.vel_max_down, i, one.vel_max_down);
  put(g.tilt_max, i, one.tilt_max);
  put(g.thr_min, i, one.thr_min);
  put(g.thr_max, i, one.thr_max);
  put(g.thr_xy_margin, i, one.thr_xy_margin);
  put(g.hover_thrust, i, one.hover_thrust);
  put(g.decouple_acceleration, i, one.decouple_acceleration);
  put(g.vel_lp_alpha, i, one.vel_lp_alpha);
  put(g.veld_lp_alpha, i, one.veld_lp_alpha);
}
template <class F>
inline void gather(AllocationOf<F>& a, int i, const AllocationOf<float>& one) {
  if constexpr (lane_count<F> == 1)
    a = one;
  else
    a.set_lane(i, one);
}
template <class D>
inline void gather(AirframeOf<D>& a, int i, const Px4LanePlan& p) {
  put(a.mass, i, p.mass);
  for (int k = 0; k < 3; ++k) {
    put(a.inertia[k], i, p.inertia[k]);
    put(a.wind[k], i, p.wind[k]);
  }
  put(a.k_T, i, p.k_T);
  put(a.k_m, i, p.k_m);
  put(a.c_d, i, p.c_d);
  put(a.c_r, i, p.c_r);
  put(a.K_t, i, p.K_t);
  put(a.R_a, i, p.R_a);
  put(a.tau_up, i, p.tau_up);
  put(a.tau_down, i, p.tau_down);
  put(a.omega_max, i, p.omega_max);
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 3; ++k) put(a.rotor_position[r][k], i, p.rotor_position[r][k]);
    put(a.spin[r], i, p.spin[r]);
  }
}

/// The state derivative at time t (metrics included). Every sum is in the order Eigen's
/// expressions computed it for the scalar path this replaced (its SSE2 quaternion product and
/// 4-vector norms included), so that the scalar results kept their bits.
template <class D>
inline void derivative(const AirframeOf<D>& a, bool drag, const Held<D>& u, const double ref[3], double t,
                       const State<D>& s, State<D>& d) {
  const D qw = s[kQ], qx = s[kQ + 1], qy = s[kQ + 2], qz = s[kQ + 3];
  // R(q), body to NED, as Eigen's toRotationMatrix.
  const D tx = D(2.0) * qx, ty = D(2.0) * qy, tz = D(2.0) * qz;
  const D twx = tx * qw, twy = ty * qw, twz = tz * qw, txx = tx * qx, txy = ty * qx, txz = tz * qx;
  const D tyy = ty * qy, tyz = tz * qy, tzz = tz * qz;
  const D R[3][3] = {{D(1.0) - (tyy + tzz), txy - twz, txz + twy},
                     {txy + twz, D(1.0) - (txx + tzz), tyz - twx},
                     {txz - twy, tyz + twx, D(1.0) - (txx + tyy)}};
  const D* v = &s[kV];
  const D* w = &s[kW];
  // Rotor forces and moments in body axes, with rotor drag and rolling moment.
  D F[3] = {D(0.0), D(0.0), D(0.0)}, M[3] = {D(0.0), D(0.0), D(0.0)};
  const D dv[3] = {v[0] - a.wind[0], v[1] - a.wind[1], v[2] - a.wind[2]};
  D air[3];
  for (int i = 0; i < 3; ++i) air[i] = R[0][i] * dv[0] + R[1][i] * dv[1] + R[2][i] * dv[2];
  for (int r = 0; r < 4; ++r) {
    const D* pos = a.rotor_position[r];
    const D omega = s[kRotor + r];
    const D T = a.k_T * omega * omega;
    const D thrust_z = -T;
    F[0] = F[0] + D(0.0);
    F[1] = F[1] + D(0.0);
    F[2] = F[2] + thrust_z;
    const D c[3] = {pos[1] * thrust_z - pos[2] * D(0.0), pos[2] * D(0.0) - pos[0] * thrust_z,
                    pos[0] * D(0.0) - pos[1] * D(0.0)};
    M[0] = M[0] + (c[0] + D(0.0));
    M[1] = M[1] + (c[1] + D(0.0));
    M[2] = M[2] + (c[2] + a.spin[r] * a.k_m * T);
    if (drag) {
      const D hub[2] = {air[0] + (w[1] * pos[2] - w[2] * pos[1]), air[1] + (w[2] * pos[0] - w[0] * pos[2])};
      const D speed = abs_of(omega);
      const D k = -speed * a.c_d;
      const D Dr[3] = {k * hub[0], k * hub[1], k * D(0.0)};
      for (int i = 0; i < 3; ++i) F[i] = F[i] + Dr[i];
      const D kr = speed * a.c_r;
      const D roll[3] = {kr * hub[0], kr * hub[1], kr * D(0.0)};
      const D cD[3] = {pos[1] * Dr[2] - pos[2] * Dr[1], pos[2] * Dr[0] - pos[0] * Dr[2],
                       pos[0] * Dr[1] - pos[1] * Dr[0]};
      for (int i = 0; i < 3; ++i) M[i] = M[i] + (cD[i] - roll[i]);
    }
  }
  // R F: Eigen computed rows 0 and 1 as one SSE2 packet, left to right, and row 2 (a strided
  // row) as an unrolled sum that pairs the last two terms first.
  const D RF[3] = {R[0][0] * F[0] + R[0][1] * F[1] + R[0][2] * F[2], R[1][0] * F[0] + R[1][1] * F[1] + R[1][2] * F[2],
                   R[2][0] * F[0] + (R[2][1] * F[1] + R[2][2] * F[2])};
  for (int i = 0; i < 3; ++i) d[kP + i] = v[i];
  d[kV + 0] = D(0.0) + RF[0] / a.mass;
  d[kV + 1] = D(0.0) + RF[1] / a.mass;
  d[kV + 2] = D(px4_gravity) + RF[2] / a.mass;
  // q (x) (0, w), as Eigen's SSE2 quaternion product lays out its sums (b_w = 0 kept).
  {
    const D bx = w[0], by = w[1], bz = w[2], bw = D(0.0);
    const D rx = (qw * bx + qy * bz) - (qz * by - qx * bw);
    const D ry = (qw * by + qy * bw) + (qz * bx - qx * bz);
    const D rz = (qw * bz - qy * bx) + (qz * bw + qx * by);
    const D rw = (qw * bw - qy * by) - (qz * bz + qx * bx);
    d[kQ] = D(0.5) * rw;
    d[kQ + 1] = D(0.5) * rx;
    d[kQ + 2] = D(0.5) * ry;
    d[kQ + 3] = D(0.5) * rz;
  }
  const D Jw[3] = {a.inertia[0] * w[0], a.inertia[1] * w[1], a.inertia[2] * w[2]};
  const D wJw[3] = {w[1] * Jw[2] - w[2] * Jw[1], w[2] * Jw[0] - w[0] * Jw[2], w[0] * Jw[1] - w[1] * Jw[0]};
  for (int i = 0; i < 3; ++i) d[kW + i] = (M[i] - wJw[i]) / a.inertia[i];
  for (int r = 0; r < 4; ++r) d[kRotor + r] = (u.command[r] - s[kRotor + r]) / u.tau[r];
  // Metrics.
  const D e[3] = {s[kP] - D(ref[0]), s[kP + 1] - D(ref[1]), s[kP + 2] - D(ref[2])};
  const D e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  const D dq = abs_of(qw * u.q_sp[0] + qx * u.q_sp[1] + qy * u.q_sp[2] + qz * u.q_sp[3]);
  const D phi = D(2.0) * acos_of(fmin_of(dq, D(1.0)));
  const D P = (RF[0] * v[0] + RF[1] * v[1] + RF[2] * v[2]) + (M[0] * w[0] + M[1] * w[1] + M[2] * w[2]);
  D shaft = 0.0, copper = 0.0;
  for (int r = 0; r < 4; ++r) {
    const D omega = s[kRotor + r];
    const D torque = a.k_m * (a.k_T * omega * omega);
    shaft = shaft + torque * omega;
    const D current = torque / a.K_t;
    copper = copper + a.R_a * current * current;
  }
  d[kM] = e2;
  d[kM + 1] = D(t) * sqrt_of(e2);
  d[kM + 2] = phi * phi;
  d[kM + 3] = P;
  d[kM + 4] = P * P;
  d[kM + 5] = shaft;
  d[kM + 6] = copper;
}

/// A 4-vector (w, x, y, z) divided by its norm when that is positive, as Eigen's normalize()
/// of a Vector4d sums the squares: two lanes of SSE2, then across.
template <class D>
inline void normalize4(D& c0, D& c1, D& c2, D& c3) {
  const D n2 = (c0 * c0 + c2 * c2) + (c1 * c1 + c3 * c3);
  const auto positive = n2 > D(0.0);
  const D n = sqrt_of(n2);
  c0 = select(positive, c0 / n, c0);
  c1 = select(positive, c1 / n, c1);
  c2 = select(positive, c2 / n, c2);
  c3 = select(positive, c3 / n, c3);
}

template <class D>
inline Seen<D> seen_of(const State<D>& x) {
  Seen<D> s;
  for (int i = 0; i < kSeen; ++i) s[static_cast<std::size_t>(i)] = x[static_cast<std::size_t>(i)];
  return s;
}

template <class D, class F>
inline Vec3<F> vec_f(const D* v) {
  return {to_float(v[0]), to_float(v[1]), to_float(v[2])};
}

/// One run per lane of `plans` (n of them, n <= lanes; the unused lanes repeat the first),
/// into out[0..n). `sink` (W = 1 only) receives every `sink_every`-th instant.
template <class F, class D>
void run(const Px4Schedule& sc, const Px4LanePlan* const* plans, int n, Px4Raw* out,
         const std::function<void(const Px4Sample&)>* sink = nullptr, int sink_every = 20) {
  constexpr int W = lane_count<D>;
  static_assert(lane_count<F> == W);
  using MF = Mask<F>;
  using MD = Mask<D>;
  const Px4LanePlan* lanes[W];
  for (int i = 0; i < W; ++i) lanes[i] = plans[i < n ? i : 0];

  AirframeOf<D> a;
  RateGainsOf<F> rate_gains;
  AttitudeGainsOf<F> attitude_gains;
  PositionGainsOf<F> position_gains;
  AllocationOf<F> alloc;
  F gyro_hz, gyro_cutoff, dgyro_cutoff, thr_mdl_fac, esc_min, esc_max, hover, trim_actuator;
  D trim_rotor;
  long slot_period[W];
  long max_delay = 0;
  for (int i = 0; i < W; ++i) {
    const Px4LanePlan& p = *lanes[i];
    gather(a, i, p);
    gather(rate_gains, i, p.rate);
    gather(attitude_gains, i, p.attitude);
    gather(position_gains, i, p.position);
    gather(alloc, i, p.allocation);
    put(gyro_hz, i, p.gyro_hz);
    put(gyro_cutoff, i, p.gyro_cutoff_hz);
    put(dgyro_cutoff, i, p.dgyro_cutoff_hz);
    put(thr_mdl_fac, i, p.thr_mdl_fac);
    put(esc_min, i, p.esc_min);
    put(esc_max, i, p.esc_max);
    put(hover, i, p.hover);
    put(trim_actuator, i, p.trim_actuator);
    put(trim_rotor, i, p.trim_rotor_speed);
    slot_period[i] = p.delay_steps + 1;
    if (p.delay_steps > max_delay) max_delay = p.delay_steps;
  }
  bool same_delay = true;
  for (int i = 1; i < W; ++i) same_delay = same_delay && slot_period[i] == slot_period[0];

  // Gusts: one sample per plant step, held over its four stages, each lane its own filters and
  // streams. The whole batch calm keeps the loop as it was without them; in a mixed batch a
  // calm lane keeps its plain wind (a select, not a zero gust, so even a -0 wind keeps its bits).
  bool turbulent = false;
  for (int i = 0; i < W; ++i) turbulent = turbulent || lanes[i]->turbulence_w20 > 0.0;
  std::optional<DrydenTurbulenceOf<D>> gust;
  D mean_wind[3] = {a.wind[0], a.wind[1], a.wind[2]};
  MD gusty = mask_all<D>(false);
  if (turbulent) {
    DrydenOptions options[W];  // a plain array: no container instantiated in the kernels
    D w20 = D(0.0);
    for (int i = 0; i < W; ++i) {
      const Px4LanePlan& p = *lanes[i];
      options[i].w20 = p.turbulence_w20;
      options[i].altitude = p.turbulence_altitude;
      options[i].airspeed = p.turbulence_airspeed;
      options[i].heading = p.turbulence_heading;
      options[i].dt = sc.h_us * 1e-6;
      options[i].seed = p.turbulence_seed;
      put(w20, i, p.turbulence_w20);
    }
    gust.emplace(options);
    gusty = w20 > D(0.0);
  }

  PositionControllerOf<F> position(position_gains);
  AttitudeControllerOf<F> attitude(attitude_gains);
  RateControllerOf<F> rate(rate_gains, F(sc.rate_dt_nominal));
  GyroAxisFilterOf<F> gyro[3];
  for (auto& g : gyro) g = GyroAxisFilterOf<F>(gyro_hz, gyro_cutoff, dgyro_cutoff, F(sc.inverse_dt));

  const int h_us = sc.h_us;
  const double h = h_us * 1e-6;
  State<D> x;
  for (auto& c : x) c = D(0.0);
  for (int i = 0; i < 3; ++i) x[static_cast<std::size_t>(kP + i)] = D(sc.p0[i]);
  for (int i = 0; i < 4; ++i) x[static_cast<std::size_t>(kQ + i)] = D(sc.q0[i]);
  for (int r = 0; r < 4; ++r) x[static_cast<std::size_t>(kRotor + r)] = trim_rotor;
  Held<D> held;
  for (int i = 0; i < 4; ++i) held.q_sp[i] = x[static_cast<std::size_t>(kQ + i)];

  // What is published before the first run: the vehicle hovers in trim at its initial attitude.
  const Quat<F> q0{F(static_cast<float>(sc.q0[0])), F(static_cast<float>(sc.q0[1])),
                   F(static_cast<float>(sc.q0[2])), F(static_cast<float>(sc.q0[3]))};
  attitude.set_setpoint(q0, F(0.f));
  Vec3<F> rates_sp{};
  F rates_thrust = hover;
  AttitudeSetpointOf<F> att_sp{q0, F(0.f), hover};
  bool att_sp_new = false;
  Vec3<F> torque{};
  ActuatorsOf<F> u;
  u.fill(trim_actuator);
  AllocationStatusOf<F> status;
  bool status_new = false;
  long last_status_us = -1, last_rate_us = -1, last_pos_us = -1;
  long n_alloc = 0;
  CountOf<F> n_sat{}, pos_failed{};
  D speed_cmd[4] = {trim_rotor, trim_rotor, trim_rotor, trim_rotor};

  // The delay ring holds what the loops see: lane i reads slot (k + 1) mod (n_i + 1), which it
  // last wrote n_i steps ago.
  std::vector<Seen<D>> ring(static_cast<std::size_t>(max_delay + 1), seen_of(x));
  auto slot = [&](long k, int i) { return static_cast<std::size_t>((k + 1) % slot_period[i]); };

  D pos_max = 0.0, t_settle = 0.0, x_max = -1e300, min_cos_tilt = 1.0, peak_current = 0.0;
  bool any_after_step = false;
  MD alive = mask_all<D>(true);
  // Lane i of the run so far into out[i], frozen there when it diverges.
  auto record = [&](int i, double t_end, bool diverged) {
    if (i >= n) return;
    Px4Raw& r = out[i];
    for (int k = 0; k < 7; ++k) r.m[k] = lane(x[static_cast<std::size_t>(kM + k)], i);
    r.T_flown = t_end;
    r.pos_max = lane(pos_max, i);
    r.t_settle = lane(t_settle, i);
    r.x_max = lane(x_max, i);
    r.min_cos_tilt = lane(min_cos_tilt, i);
    r.peak_current = lane(peak_current, i);
    r.any_after_step = any_after_step;
    r.diverged = diverged;
    r.t_div = diverged ? t_end : 0.0;
    r.n_alloc = n_alloc;
    r.n_sat = lane(n_sat, i);
    r.pos_update_failed = static_cast<int>(lane(pos_failed, i));
    for (int k = 0; k < 3; ++k) {
      r.p[k] = lane(x[static_cast<std::size_t>(kP + k)], i);
      r.v[k] = lane(x[static_cast<std::size_t>(kV + k)], i);
      r.w[k] = lane(x[static_cast<std::size_t>(kW + k)], i);
    }
    for (int k = 0; k < 4; ++k) {
      r.q[k] = lane(x[static_cast<std::size_t>(kQ + k)], i);
      r.rotor[k] = lane(x[static_cast<std::size_t>(kRotor + k)], i);
    }
  };
  double T_flown = 0.0;

  for (long k = 0; k < sc.steps; ++k) {
    const long t_us = k * h_us;
    const double t = t_us * 1e-6;
    Seen<D> seen;
    if (same_delay) {
      seen = ring[slot(k, 0)];
    } else {
      for (int i = 0; i < W; ++i) {
        const Seen<D>& from = ring[slot(k, i)];
        for (std::size_t c = 0; c < kSeen; ++c) put(seen[c], i, lane(from[c], i));
      }
    }
    // (1) gyro, rate controller, allocator, motor output.
    if (t_us % sc.gyro_period_us == 0) {
      const long tick = t_us / sc.gyro_period_us;
      const Vec3<F> w = vec_f<D, F>(&seen[kW]);
      for (int ax = 0; ax < 3; ++ax) gyro[ax].sample(w[ax]);
      if (tick % sc.rate_divider == 0) {
        const F dt = last_rate_us < 0 ? F(sc.rate_dt_nominal)
                                      : clampf(F(static_cast<float>(t_us - last_rate_us) * 1e-6f), 0.000125f, 0.02f);
        if (status_new) {
          rate.set_saturation(status.torque_achieved, status.unallocated_torque);
          status_new = false;
        }
        const Vec3<F> rf{gyro[0].rate(), gyro[1].rate(), gyro[2].rate()};
        const Vec3<F> af{gyro[0].acceleration(), gyro[1].acceleration(), gyro[2].acceleration()};
        torque = rate.update(rates_sp, rf, af, dt);
        u = alloc.allocate(torque, Vec3<F>{F(0.f), F(0.f), -rates_thrust}, dt);
        if (last_status_us < 0 || t_us - last_status_us >= 5000) {
          status = alloc.status();
          status_new = true;
          last_status_us = t_us;
        }
        ++n_alloc;
        count_if(n_sat, !status.torque_achieved);
        for (int i = 0; i < 4; ++i) {
          F cmd = motor_speed_command_of(u[static_cast<std::size_t>(i)], thr_mdl_fac, esc_min, esc_max);
          if (sc.quantize_esc) cmd = each_lane(cmd, [](float c) { return static_cast<float>(std::lround(c)); });
          speed_cmd[i] = fmin_of(to_double(cmd), a.omega_max);
        }
        last_rate_us = t_us;
      }
      // (2) attitude controller.
      if (tick % sc.attitude_divider == 0) {
        if (att_sp_new) {
          attitude.set_setpoint(att_sp.q_d, att_sp.yaw_rate);
          att_sp_new = false;
        }
        rates_sp = attitude.update(Quat<F>{to_float(seen[kQ]), to_float(seen[kQ + 1]), to_float(seen[kQ + 2]),
                                           to_float(seen[kQ + 3])});
        rates_thrust = att_sp.thrust;
      }
    }
    // (3) position controller.
    if (t_us % sc.position_period_us == 0) {
      const F dt = last_pos_us < 0 ? F(static_cast<float>(sc.position_period_us) * 1e-6f)
                                   : clampf(F(static_cast<float>(t_us - last_pos_us) * 1e-6f), 0.002f, 0.04f);
      SetpointNumbers sp;
      task_setpoint_numbers(sc.task, t, sp);
      auto f = [](double c) { return F(static_cast<float>(c)); };
      const SetpointOf<F> spf{{f(sp.position[0]), f(sp.position[1]), f(sp.position[2])},
                              {f(sp.velocity[0]), f(sp.velocity[1]), f(sp.velocity[2])},
                              {f(sp.acceleration[0]), f(sp.acceleration[1]), f(sp.acceleration[2])},
                              f(sp.yaw),
                              f(sp.yaw_rate)};
      AttitudeSetpointOf<F> next;
      const MF ok = position.update(vec_f<D, F>(&seen[kP]), vec_f<D, F>(&seen[kV]), spf, dt, next);
      count_if(pos_failed, !ok);
      att_sp = next;
      att_sp_new = true;
      // The float setpoint is a unit quaternion only to float rounding, and near zero error the
      // angle 2 acos|<q, q_sp>| is that rounding: the metric normalises it in double (summing
      // the squares as Eigen's Quaterniond::normalized() does, x, y, z, w).
      D qs[4] = {to_double(next.q_d.w), to_double(next.q_d.x), to_double(next.q_d.y), to_double(next.q_d.z)};
      normalize4(qs[1], qs[2], qs[3], qs[0]);
      for (int i = 0; i < 4; ++i) held.q_sp[i] = qs[i];
      last_pos_us = t_us;
    }
    if constexpr (W == 1) {
      if (sink && *sink && k % sink_every == 0) {
        Px4Sample row;
        row.t = t;
        row.position = {x[kP], x[kP + 1], x[kP + 2]};
        row.velocity = {x[kV], x[kV + 1], x[kV + 2]};
        row.omega = {x[kW], x[kW + 1], x[kW + 2]};
        row.q = {x[kQ], x[kQ + 1], x[kQ + 2], x[kQ + 3]};
        row.reference = task_reference(sc.task, t);
        row.error = (row.position - row.reference).norm();
        row.rotor_speed = {x[kRotor], x[kRotor + 1], x[kRotor + 2], x[kRotor + 3]};
        row.speed_command = {speed_cmd[0], speed_cmd[1], speed_cmd[2], speed_cmd[3]};
        row.actuator = {u[0], u[1], u[2], u[3]};
        row.thrust_sp = att_sp.thrust;
        row.thrust_alloc = rates_thrust;
        row.torque_sp = {torque.x, torque.y, torque.z};
        row.rate_sp = {rates_sp.x, rates_sp.y, rates_sp.z};
        const Eigen::Quaterniond q(x[kQ], x[kQ + 1], x[kQ + 2], x[kQ + 3]);
        const Eigen::Quaterniond q_sp(held.q_sp[0], held.q_sp[1], held.q_sp[2], held.q_sp[3]);
        const double dq = std::fabs(q.dot(q_sp));
        row.attitude_error_deg = 2.0 * std::acos(std::fmin(dq, 1.0)) * 180.0 / M_PI;
        row.saturated = !status.torque_achieved;
        (*sink)(row);
      }
    }
    // (4) the plant step, commands held, and the wind with this step's gust. The model's frame
    // is north-west-up: east and down change sign.
    if (turbulent) {
      if (k > 0) gust->step();
      const auto& g = gust->gust_I();
      a.wind[0] = select(gusty, mean_wind[0] + g.x(), mean_wind[0]);
      a.wind[1] = select(gusty, mean_wind[1] - g.y(), mean_wind[1]);
      a.wind[2] = select(gusty, mean_wind[2] - g.z(), mean_wind[2]);
    }
    for (int i = 0; i < 4; ++i) {
      held.command[i] = speed_cmd[i];
      held.tau[i] = select(speed_cmd[i] > x[static_cast<std::size_t>(kRotor + i)], a.tau_up, a.tau_down);
    }
    // px4-step: the step's midpoint decides the reference branch.
    double ref[3][3];  // at t, t + h/2, t + h
    if (sc.task == Task::step) {
      task_reference_numbers(sc.task, t + 0.5 * h, ref[0]);
      for (int i = 0; i < 3; ++i) ref[1][i] = ref[2][i] = ref[0][i];
    } else {
      task_reference_numbers(sc.task, t, ref[0]);
      task_reference_numbers(sc.task, t + 0.5 * h, ref[1]);
      task_reference_numbers(sc.task, t + h, ref[2]);
    }
    auto add = [](const State<D>& s, const State<D>& d, double step) {
      State<D> r;
      for (std::size_t i = 0; i < kN; ++i) r[i] = s[i] + D(step) * d[i];
      return r;
    };
    State<D> k1, k2, k3, k4;
    derivative(a, sc.rotor_drag, held, ref[0], t, x, k1);
    derivative(a, sc.rotor_drag, held, ref[1], t + 0.5 * h, add(x, k1, 0.5 * h), k2);
    derivative(a, sc.rotor_drag, held, ref[1], t + 0.5 * h, add(x, k2, 0.5 * h), k3);
    derivative(a, sc.rotor_drag, held, ref[2], t + h, add(x, k3, h), k4);
    const D h6 = h / 6.0;
    for (std::size_t i = 0; i < kN; ++i) x[i] = x[i] + h6 * (k1[i] + D(2.0) * k2[i] + D(2.0) * k3[i] + k4[i]);
    normalize4(x[kQ], x[kQ + 1], x[kQ + 2], x[kQ + 3]);
    if (same_delay) {
      ring[slot(k, 0)] = seen_of(x);
    } else {
      for (int i = 0; i < W; ++i) {
        Seen<D>& to = ring[slot(k, i)];
        for (std::size_t c = 0; c < kSeen; ++c) put(to[c], i, lane(x[c], i));
      }
    }

    const double t_end = (k + 1) * h_us * 1e-6;
    T_flown = t_end;
    double ref_end[3];
    task_reference_numbers(sc.task, t_end, ref_end);
    const D e0 = x[kP] - D(ref_end[0]), e1 = x[kP + 1] - D(ref_end[1]), e2 = x[kP + 2] - D(ref_end[2]);
    const D e = sqrt_of(e0 * e0 + e1 * e1 + e2 * e2);
    pos_max = fmax_of(pos_max, e);
    t_settle = select(e > D(0.05), D(t_end), t_settle);
    // acos is monotone: the largest tilt is the angle of the smallest R_22, taken once at the end.
    const D tx = D(2.0) * x[kQ + 1], ty = D(2.0) * x[kQ + 2];
    min_cos_tilt = fmin_of(min_cos_tilt, D(1.0) - (tx * x[kQ + 1] + ty * x[kQ + 2]));
    for (int i = 0; i < 4; ++i) {
      const D omega = x[static_cast<std::size_t>(kRotor + i)];
      peak_current = fmax_of(peak_current, a.k_m * (a.k_T * omega * omega) / a.K_t);
    }
    if (t_end >= 1.0) {
      x_max = fmax_of(x_max, x[kP]);
      any_after_step = true;
    }
    MD finite = finite_of(x[kQ]);
    for (int i : {kP, kP + 1, kP + 2, kV, kV + 1, kV + 2, kW, kW + 1, kW + 2, kRotor, kRotor + 1, kRotor + 2,
                  kRotor + 3})
      finite = finite && finite_of(x[static_cast<std::size_t>(i)]);
    const MD dies = alive && (!finite || e > D(sc.divergence_radius));
    if (any(dies)) {
      for (int i = 0; i < W; ++i)
        if (lane(dies, i)) record(i, t_end, true);
      alive = alive && !dies;
      if (!any(alive)) return;
    }
  }
  for (int i = 0; i < W; ++i)
    if (lane(alive, i)) record(i, T_flown, false);
}

}  // namespace loop
}  // namespace quadtune::px4
