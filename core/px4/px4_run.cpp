#include "core/px4/px4_run.hpp"

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "core/px4/gyro_filter.hpp"

namespace quadtune::px4 {

namespace {

constexpr double kG = 9.80665;

// The plant state and the metric integrals, integrated together so that every RK4 stage
// scores the error it flies.
struct State {
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector4d rotor = Eigen::Vector4d::Zero();
  // Integrals: |e|^2, t |e|, phi^2, P_wrench, P_wrench^2, P_shaft, P_copper.
  std::array<double, 7> m{};
};

struct Derivative {
  Eigen::Vector3d p, v, w;
  Eigen::Vector4d q;  // w, x, y, z
  Eigen::Vector4d rotor;
  std::array<double, 7> m{};
};

State add(const State& s, const Derivative& d, double h) {
  State r = s;
  r.p += h * d.p;
  r.v += h * d.v;
  r.w += h * d.w;
  r.q.w() += h * d.q[0];
  r.q.x() += h * d.q[1];
  r.q.y() += h * d.q[2];
  r.q.z() += h * d.q[3];
  r.rotor += h * d.rotor;
  for (std::size_t i = 0; i < r.m.size(); ++i) r.m[i] += h * d.m[i];
  return r;
}

struct Plant {
  const Airframe& a;
  bool drag;
  Eigen::Vector3d wind;
  Eigen::Vector3d inertia;
  Eigen::Vector4d command;   // held over the step
  Eigen::Vector4d tau;       // per rotor, chosen at the step's start
  Eigen::Quaterniond q_sp;   // the newest attitude setpoint, for the attitude error
  Task task;
  double t_branch = 0.0;     // px4-step: the step's midpoint decides the reference branch

  // Rotor forces and moments in body axes, with rotor drag and rolling moment.
  void wrench(const State& s, const Eigen::Matrix3d& R, Eigen::Vector3d& F, Eigen::Vector3d& M) const {
    F.setZero();
    M.setZero();
    const Eigen::Vector3d air_body = R.transpose() * (s.v - wind);
    for (int i = 0; i < 4; ++i) {
      const Rotor& r = a.rotors[static_cast<std::size_t>(i)];
      const double T = a.k_T * s.rotor[i] * s.rotor[i];
      const Eigen::Vector3d thrust(0.0, 0.0, -T);
      F += thrust;
      M += r.position.cross(thrust) + Eigen::Vector3d(0.0, 0.0, r.spin * a.k_m * T);
      if (drag) {
        const Eigen::Vector3d hub = air_body + s.w.cross(r.position);
        const Eigen::Vector3d perp(hub.x(), hub.y(), 0.0);
        const double speed = std::fabs(s.rotor[i]);
        const Eigen::Vector3d D = -speed * a.c_d * perp;
        F += D;
        M += r.position.cross(D) - speed * a.c_r * perp;
      }
    }
  }

  Derivative derivative(double t, const State& s) const {
    Derivative d;
    const Eigen::Matrix3d R = s.q.toRotationMatrix();
    Eigen::Vector3d F, M;
    wrench(s, R, F, M);
    d.p = s.v;
    d.v = Eigen::Vector3d(0.0, 0.0, kG) + R * F / a.mass;
    const Eigen::Quaterniond qd = s.q * Eigen::Quaterniond(0.0, s.w.x(), s.w.y(), s.w.z());
    d.q = 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
    const Eigen::Vector3d Jw = inertia.cwiseProduct(s.w);
    d.w = (M - s.w.cross(Jw)).cwiseQuotient(inertia);
    for (int i = 0; i < 4; ++i) d.rotor[i] = (command[i] - s.rotor[i]) / tau[i];
    // Metrics.
    const Eigen::Vector3d ref = task_reference(task, task == Task::step ? t_branch : t);
    const double e2 = (s.p - ref).squaredNorm();
    const double dq = std::fabs(s.q.w() * q_sp.w() + s.q.x() * q_sp.x() + s.q.y() * q_sp.y() + s.q.z() * q_sp.z());
    const double phi = 2.0 * std::acos(std::fmin(dq, 1.0));
    const double P = (R * F).dot(s.v) + M.dot(s.w);
    double shaft = 0.0, copper = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double T = a.k_T * s.rotor[i] * s.rotor[i];
      const double torque = a.k_m * T;
      shaft += torque * s.rotor[i];
      const double current = torque / a.K_t;
      copper += a.R_a * current * current;
    }
    d.m = {e2, t * std::sqrt(e2), phi * phi, P, P * P, shaft, copper};
    return d;
  }
};

V3 to_f(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
Q4 to_f(const Eigen::Quaterniond& q) {
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}
Eigen::Vector3d to_d(V3 v) { return {v.x, v.y, v.z}; }

double esc_min_of(const Airframe& a, const CascadeSettings& s) { return s.esc_from_params ? s.esc_min : a.esc_min; }
double esc_max_of(const Airframe& a, const CascadeSettings& s) { return s.esc_from_params ? s.esc_max : a.esc_max; }

// What the loops see at one instant.
struct Seen {
  Eigen::Vector3d p, v, w;
  Eigen::Quaterniond q;
};

}  // namespace

Trim trim_of(const Airframe& a, const CascadeSettings& s) {
  Trim t;
  t.rotor_speed = std::sqrt(a.mass * kG / (4.0 * a.k_T));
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
  const int h_us = o.step_us;
  const double h = h_us * 1e-6;
  const double duration = o.duration > 0.0 ? o.duration : default_duration(o.task);
  const long steps = std::lround(duration / h);
  const long delay_steps = std::lround(o.delay / h);
  if (std::fabs(delay_steps * h - o.delay) > 1e-9)
    throw SettingsError("delay = " + std::to_string(o.delay) + " s: must be a whole number of plant steps of " +
                        std::to_string(h_us) + " us");
  if (!o.rotor_drag && o.wind_ned.norm() > 0.0)
    throw SettingsError("a wind acts on the airframe only through rotor drag; turn rotor drag on or remove the wind");
  if (s.gyro_period_us % h_us != 0 || s.position_period_us % h_us != 0)
    throw SettingsError("the loop periods must be whole numbers of the plant step of " + std::to_string(h_us) + " us");

  const Trim trim = trim_of(a, s);
  float hover = s.thr_hover_param;
  const bool use_trim = o.hover == HoverThrust::trim || (o.hover == HoverThrust::automatic && s.use_hover_estimate);
  if (use_trim) hover = static_cast<float>(trim.hover_thrust);
  hover = clampf(hover, 0.05f, 0.9f);

  PositionGains pg = s.position;
  pg.hover_thrust = hover;
  PositionController position(pg);
  AttitudeController attitude(s.attitude);
  const float rate_dt_nominal = static_cast<float>(s.rate_divider * s.gyro_period_us) * 1e-6f;
  RateController rate(s.rate, rate_dt_nominal);
  ControlAllocator alloc(s.rotors, s.ca_method);
  alloc.set_previous({static_cast<float>(trim.actuator), static_cast<float>(trim.actuator),
                      static_cast<float>(trim.actuator), static_cast<float>(trim.actuator)});
  const float inverse_dt = 1.f / clampf(static_cast<float>(s.gyro_period_us) * 1e-6f, 0.00002f, 0.02f);
  GyroAxisFilter gyro[3];
  for (auto& g : gyro) g = GyroAxisFilter(s.gyro_hz, s.gyro_cutoff_hz, s.dgyro_cutoff_hz, inverse_dt);

  const TaskStart start = task_start(o.task);
  State x;
  x.p = start.position;
  x.q = Eigen::Quaterniond(std::cos(start.yaw / 2.0), 0.0, 0.0, std::sin(start.yaw / 2.0));
  x.rotor.setConstant(trim.rotor_speed);

  Plant plant{a, o.rotor_drag, o.wind_ned, a.inertia(), Eigen::Vector4d::Constant(trim.rotor_speed),
              Eigen::Vector4d::Constant(a.tau_up), x.q, o.task, 0.0};

  // What is published before the first run: the vehicle hovers in trim at its initial attitude.
  const Q4 q0 = to_f(x.q);
  attitude.set_setpoint(q0, 0.f);
  V3 rates_sp{};
  float rates_thrust = hover;
  AttitudeSetpoint att_sp{q0, 0.f, hover};
  bool att_sp_new = false;
  V3 torque{};
  Actuators u{};
  u.fill(static_cast<float>(trim.actuator));
  AllocationStatus status;
  bool status_new = false;
  long last_status_us = -1;
  long last_rate_us = -1, last_pos_us = -1;
  long n_alloc = 0, n_sat = 0;
  Eigen::Vector4d speed_cmd = Eigen::Vector4d::Constant(trim.rotor_speed);

  // The delay ring holds what the loops see: the state `delay_steps` steps ago.
  std::vector<Seen> ring(static_cast<std::size_t>(delay_steps + 1), Seen{x.p, x.v, x.w, x.q});

  Px4Metrics r;
  r.hover_thrust = hover;
  r.hover_thrust_trim = static_cast<float>(trim.hover_thrust);
  r.hover_rotor_speed = trim.rotor_speed;
  double T_flown = 0.0;
  double x_max = -1e300;
  bool any_after_step = false;

  for (long k = 0; k < steps; ++k) {
    const long t_us = k * h_us;
    const double t = t_us * 1e-6;
    // Slot (k + 1) mod (n + 1) was last written n steps ago: the state the loops see.
    const Seen& seen = ring[static_cast<std::size_t>((k + 1) % (delay_steps + 1))];
    // (1) gyro, rate controller, allocator, motor output.
    if (t_us % s.gyro_period_us == 0) {
      const long n = t_us / s.gyro_period_us;
      const V3 w = to_f(seen.w);
      for (int ax = 0; ax < 3; ++ax) gyro[ax].sample(w[ax]);
      if (n % s.rate_divider == 0) {
        const float dt = last_rate_us < 0 ? rate_dt_nominal
                                          : clampf(static_cast<float>(t_us - last_rate_us) * 1e-6f, 0.000125f, 0.02f);
        if (status_new) {
          rate.set_saturation(status.torque_achieved, status.unallocated_torque);
          status_new = false;
        }
        const V3 rf{gyro[0].rate(), gyro[1].rate(), gyro[2].rate()};
        const V3 af{gyro[0].acceleration(), gyro[1].acceleration(), gyro[2].acceleration()};
        torque = rate.update(rates_sp, rf, af, dt);
        u = alloc.allocate(torque, V3{0.f, 0.f, -rates_thrust}, dt);
        if (last_status_us < 0 || t_us - last_status_us >= 5000) {
          status = alloc.status();
          status_new = true;
          last_status_us = t_us;
        }
        ++n_alloc;
        if (!status.torque_achieved) ++n_sat;
        for (int i = 0; i < 4; ++i) {
          float cmd = motor_speed_command(u[static_cast<std::size_t>(i)], s.thr_mdl_fac,
                                          static_cast<float>(esc_min_of(a, s)), static_cast<float>(esc_max_of(a, s)));
          if (o.quantize_esc) cmd = static_cast<float>(std::lround(cmd));
          speed_cmd[i] = std::fmin(static_cast<double>(cmd), a.omega_max);
        }
        last_rate_us = t_us;
      }
      // (2) attitude controller.
      if (n % s.attitude_divider == 0) {
        if (att_sp_new) {
          attitude.set_setpoint(att_sp.q_d, att_sp.yaw_rate);
          att_sp_new = false;
        }
        rates_sp = attitude.update(to_f(seen.q));
        rates_thrust = att_sp.thrust;
      }
    }
    // (3) position controller.
    if (t_us % s.position_period_us == 0) {
      const float dt = last_pos_us < 0 ? static_cast<float>(s.position_period_us) * 1e-6f
                                       : clampf(static_cast<float>(t_us - last_pos_us) * 1e-6f, 0.002f, 0.04f);
      const Setpoint sp = task_setpoint(o.task, t);
      const SetpointF spf{to_f(sp.position), to_f(sp.velocity), to_f(sp.acceleration), static_cast<float>(sp.yaw),
                          static_cast<float>(sp.yaw_rate)};
      AttitudeSetpoint next;
      if (!position.update(to_f(seen.p), to_f(seen.v), spf, dt, next)) ++r.pos_update_failed;
      att_sp = next;
      att_sp_new = true;
      // The float setpoint is a unit quaternion only to float rounding, and near zero error the
      // angle 2 acos|<q, q_sp>| is that rounding: the metric normalises it in double.
      plant.q_sp = Eigen::Quaterniond(next.q_d.w, next.q_d.x, next.q_d.y, next.q_d.z).normalized();
      last_pos_us = t_us;
    }
    if (sink && k % sink_every == 0) {
      Px4Sample row;
      row.t = t;
      row.position = x.p;
      row.velocity = x.v;
      row.omega = x.w;
      row.q = {x.q.w(), x.q.x(), x.q.y(), x.q.z()};
      row.reference = task_reference(o.task, t);
      row.error = (x.p - row.reference).norm();
      row.rotor_speed = x.rotor;
      row.speed_command = speed_cmd;
      row.actuator = {u[0], u[1], u[2], u[3]};
      row.thrust_sp = att_sp.thrust;
      row.thrust_alloc = rates_thrust;
      row.torque_sp = to_d(torque);
      row.rate_sp = to_d(rates_sp);
      const double dq = std::fabs(x.q.dot(plant.q_sp));
      row.attitude_error_deg = 2.0 * std::acos(std::fmin(dq, 1.0)) * 180.0 / M_PI;
      row.saturated = !status.torque_achieved;
      sink(row);
    }
    // (4) the plant step, commands held.
    plant.command = speed_cmd;
    for (int i = 0; i < 4; ++i) plant.tau[i] = speed_cmd[i] > x.rotor[i] ? a.tau_up : a.tau_down;
    plant.t_branch = t + 0.5 * h;
    const Derivative k1 = plant.derivative(t, x);
    const Derivative k2 = plant.derivative(t + 0.5 * h, add(x, k1, 0.5 * h));
    const Derivative k3 = plant.derivative(t + 0.5 * h, add(x, k2, 0.5 * h));
    const Derivative k4 = plant.derivative(t + h, add(x, k3, h));
    State next = x;
    auto combine = [&](auto& out, const auto& base, const auto& d1, const auto& d2, const auto& d3, const auto& d4) {
      out = base + (h / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
    };
    combine(next.p, x.p, k1.p, k2.p, k3.p, k4.p);
    combine(next.v, x.v, k1.v, k2.v, k3.v, k4.v);
    combine(next.w, x.w, k1.w, k2.w, k3.w, k4.w);
    combine(next.rotor, x.rotor, k1.rotor, k2.rotor, k3.rotor, k4.rotor);
    Eigen::Vector4d qv(x.q.w(), x.q.x(), x.q.y(), x.q.z());
    qv += (h / 6.0) * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
    qv.normalize();
    next.q = Eigen::Quaterniond(qv[0], qv[1], qv[2], qv[3]);
    for (std::size_t i = 0; i < x.m.size(); ++i)
      next.m[i] = x.m[i] + (h / 6.0) * (k1.m[i] + 2.0 * k2.m[i] + 2.0 * k3.m[i] + k4.m[i]);
    x = next;
    ring[static_cast<std::size_t>((k + 1) % (delay_steps + 1))] = Seen{x.p, x.v, x.w, x.q};

    const double t_end = (k + 1) * h_us * 1e-6;
    T_flown = t_end;
    const double e = (x.p - task_reference(o.task, t_end)).norm();
    r.pos_max = std::fmax(r.pos_max, e);
    if (e > 0.05) r.t_settle_5cm = t_end;
    if (t_end >= 1.0) {
      x_max = std::fmax(x_max, x.p.x());
      any_after_step = true;
    }
    const bool finite = x.p.allFinite() && x.v.allFinite() && x.w.allFinite() && x.rotor.allFinite() &&
                        std::isfinite(x.q.w());
    if (!finite || e > o.divergence_radius) {
      r.diverged = true;
      r.t_div = t_end;
      break;
    }
  }

  const double T = T_flown;
  r.T_flown = T;
  if (T > 0.0) {
    r.pos_rms = std::sqrt(x.m[0] / T);
    r.J_track = x.m[1] / T;
    r.att_rms_deg = 180.0 / M_PI * std::sqrt(x.m[2] / T);
    r.P_wrench_mean = x.m[3] / T;
    r.P_wrench_rms = std::sqrt(x.m[4] / T);
    r.P_shaft_mean = x.m[5] / T;
    r.P_copper_mean = x.m[6] / T;
  }
  r.P_elec_mean = r.P_shaft_mean + r.P_copper_mean;
  r.L = r.J_track + r.P_wrench_rms + r.P_copper_mean;
  if (o.task == Task::step) r.step_overshoot = any_after_step ? std::fmax(0.0, x_max - 1.0) : 0.0;
  r.alloc_saturated_frac = n_alloc > 0 ? static_cast<double>(n_sat) / static_cast<double>(n_alloc) : 0.0;
  r.final_position = x.p;
  r.final_velocity = x.v;
  r.final_omega = x.w;
  r.final_q = {x.q.w(), x.q.x(), x.q.y(), x.q.z()};
  r.final_rotor_speed = x.rotor;
  return r;
}

}  // namespace quadtune::px4
