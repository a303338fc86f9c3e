#pragma once
// The closed loop's right-hand side (docs/model.md#simulation): plant, controller, command
// filter, actuators, motors and the cost integrands in one ODE state, over a number type T —
// double for the scalar path (core/simulation.cpp), Lanes<W> for W runs in lockstep (the lane
// path, core/simd/lane_batch.hpp). One code for both, so every lane computes what the scalar
// run computes, operation for operation.
#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/kinematics.hpp"
#include "core/motor.hpp"
#include "core/plant.hpp"
#include "core/reductions.hpp"
#include "core/rotor_lag.hpp"
#include "core/rotor_mixer.hpp"
#include "core/sim_setup.hpp"
#include "core/lanes.hpp"
#include "core/simulation.hpp"
#include "trajgen/reference.hpp"

namespace quadtune {

template <class T>
inline EulerTrigOf<T> select(MaskOf<T> m, const EulerTrigOf<T>& a, const EulerTrigOf<T>& b) {
  EulerTrigOf<T> r = b;
  r.sf = select(m, a.sf, b.sf);
  r.cf = select(m, a.cf, b.cf);
  r.st = select(m, a.st, b.st);
  r.ct = select(m, a.ct, b.ct);
  r.ss = select(m, a.ss, b.ss);
  r.cs = select(m, a.cs, b.cs);
  return r;
}

/// What one right-hand-side evaluation knows besides the derivative; filled only when the
/// caller records or scores the sample.
template <class T>
struct StageInfoOf {
  MeasurementOf<T> y;
  Reference ref;
  ControllerOutputOf<T> out;
  ActuatorOutputOf<T> act;
  Vec4Of<T> currents = Vec4Of<T>::Zero();
  T Pm = 0.0, Pe = 0.0;
  Vec4Of<T> rotor_target = Vec4Of<T>::Zero();  ///< rotor lag: the w^2 (or w) the rotors are driven toward
};

/// kLag: the rotor lag's four states are part of the ODE (a different state size, so a
/// different instantiation: the run without them is today's code, unchanged).
///
/// Controller is a controller over the number type T = Controller::Number: double for one run,
/// Lanes<W> for W runs in lockstep (core/lanes.hpp). Everything per run (the true
/// vehicle, the wind, the rotor time constant, the noise, the gains inside the controller) is
/// of type T; everything the setup fixes (the reference, the switches, the nominal model) is
/// shared.
template <class Controller, bool kLag>
class ClosedLoop {
 public:
  using T = typename Controller::Number;
  using Mask = MaskOf<T>;
  using V3 = Vec3Of<T>;
  using SimState = Eigen::Matrix<T, kLag ? sim_index::size_rotor_lag : sim_index::size, 1>;
  using StageInfo = StageInfoOf<T>;

  /// wind_I is the sample's wind (ignored without drag); inv_tau and inv_tau_down are 1 / the
  /// rotor time constants (only with the lag; the squared-speed lag reads inv_tau alone).
  ClosedLoop(const SimSetup& s, const QuadParamsOf<T>& truth, const V3& wind_I, const T& inv_tau,
             const T& inv_tau_down, const Controller& c)
      : s_(s),
        c_(c),
        truth_(truth),
        plant_(truth_, PlantOptionsOf<T>{s.terms.drag, s.terms.gyroscopic,
                                         s.terms.drag ? wind_I : V3(V3::Zero())}),
        task_(*s.reference),
        feedforward_(s.feedforward == FeedForward::Full),
        delayed_(s.terms.delay),
        speed_lag_(s.terms.rotor_lag_state == RotorLagState::Speed),
        inv_tau_(kLag ? inv_tau : T(0.0)),
        inv_tau_down_(kLag ? inv_tau_down : T(0.0)) {}

  double duration() const { return task_.duration(); }

  Reference reference(double t) const {
    Reference r = task_.at(t);
    if (!feedforward_) {
      r.vel.setZero();
      r.acc.setZero();
      r.jerk.setZero();
      r.psi_dot = r.psi_ddot = r.psi_dddot = 0.0;
    }
    return r;
  }

  /// Measurement noise held for the current sensor period (zero in the nominal case).
  void set_noise(const V3& r, const V3& eta) {
    noise_r_ = r;
    noise_eta_ = eta;
    const T zero(0.0);
    noisy_attitude_ = eta[0] != zero || eta[1] != zero || eta[2] != zero;
  }

  /// Measurement delay: the controller sees this past grid state (with the noise held now)
  /// at every stage of the coming step (docs/model.md#measurement-delay).
  void hold_measurement(const RigidStateOf<T>& past) {
    const EulerTrigOf<T> trig(past.eta);
    held_y_.r_I = past.r_I + noise_r_;
    held_y_.v_I = past.v_I;
    held_y_.eta = past.eta + noise_eta_;
    held_y_.zeta_B = past.zeta_B;
    held_y_.eta_dot = euler_rates(trig, past.zeta_B);
    held_trig_ = EulerTrigOf<T>(held_y_.eta);
  }

  /// Turbulence: the wind the drag model sees over the coming step.
  void set_wind(const V3& wind_I) { plant_.set_wind(wind_I); }

  SimState derivative(double t, const SimState& x, StageInfo* info) const {
    return derivative(t, reference(t), x, info);
  }

  /// The same with the reference at t already sampled (the grid stage shares it with the
  /// divergence check).
  SimState derivative(double t, const Reference& ref, const SimState& x, StageInfo* info) const {
    if constexpr (lane_count<T> == 1)
      return one_run_stage(t, ref, x, info);
    else
      return stage(t, ref, x, info);
  }

 private:
  // One run (T = double): the stage with everything it calls inlined into one function (the
  // controller, the actuators, the plant, sin/cos, atan). Called out of line, each of them made
  // the stage spill its live floating-point values (no xmm register survives a call) and pass
  // its struct through memory: about 8 % of a run's instructions. Inlining moves no operation,
  // so the bits stay the same. The lanes keep the calls: their kernels are compiled once per
  // instruction set, and each W-wide stage is large enough as it is.
  [[gnu::flatten]] SimState one_run_stage(double t, const Reference& ref, const SimState& x,
                                          StageInfo* info) const {
    return stage(t, ref, x, info);
  }

  /// The right-hand side (derivative() above).
  SimState stage(double t, const Reference& ref, const SimState& x, StageInfo* info) const {
    RigidStateOf<T> rs;
    rs.r_I = x.template segment<3>(sim_index::r);
    rs.v_I = x.template segment<3>(sim_index::v);
    rs.eta = x.template segment<3>(sim_index::eta);
    rs.zeta_B = x.template segment<3>(sim_index::zeta);

    ControllerStateOf<T> cs;
    cs.xi = x.template segment<3>(sim_index::xi);
    cs.xi_eta = x.template segment<3>(sim_index::xi_eta);
    cs.att_d = x.template segment<2>(sim_index::att_d);
    cs.att_d_dot = x.template segment<2>(sim_index::att_d_dot);

    // sin/cos of the true attitude once, for W^-1 zeta, the plant and the thrust axis.
    const EulerTrigOf<T> trig(rs.eta);
    // Built whole (no default-initialised fields to overwrite); with a delay the controller
    // reads the held measurement instead.
    const MeasurementOf<T> y_now{rs.r_I + noise_r_, rs.v_I, rs.eta + noise_eta_, rs.zeta_B,
                                 euler_rates(trig, rs.zeta_B)};
    const MeasurementOf<T>& y = delayed_ ? held_y_ : y_now;

    // Without noise the controller's sin/cos of y.eta are the truth's, already taken; with a
    // delay they were taken once for the step.
    // (Lanes with and without attitude noise side by side take each its own.)
    const ControllerOutputOf<T> out =
        delayed_                   ? c_.compute(y, ref, cs, held_trig_)
        : !any(noisy_attitude_)    ? c_.compute(y, ref, cs, trig)
        : all(noisy_attitude_)     ? c_.compute(y, ref, cs)
                                   : c_.compute(y, ref, cs,
                                                select(noisy_attitude_, EulerTrigOf<T>(y.eta), trig));
    ActuatorOutputOf<T> act = actuate(truth_, s_.actuator, out.command);
    [[maybe_unused]] Vec4Of<T> rotor_target;
    [[maybe_unused]] Vec4Of<T> rotor_dot;
    if constexpr (kLag) {
      // The rotors are driven toward the commanded w^2 (unclipped in the ideal mode, as the
      // ideal mode applies the command itself; clipped in the clipped mode), or toward its
      // speeds, and the plant receives the wrench of the lagged rotors. Feasibility still
      // judges the command.
      const Vec4Of<T> lag = x.template segment<4>(sim_index::rotor_w_sq);
      rotor_target = rotor_lag_target(truth_, s_.actuator, out.command, act);
      if (speed_lag_) {
        rotor_target = rotor_speed_target(rotor_target);
        rotor_dot = rotor_speed_lag_rate(rotor_target, lag, inv_tau_, inv_tau_down_);
        apply_rotor_speed_lag(truth_, s_.actuator, lag, act);
      } else {
        rotor_dot = rotor_lag_rate(rotor_target, lag, inv_tau_);
        apply_rotor_lag(truth_, s_.actuator, lag, act);
      }
    }
    const RigidStateDerivativeOf<T> d = plant_.derivative(rs, act.applied, act.w, trig);

    const V3 thrust_I = thrust_axis_I(trig) * act.applied.F;
    const T Pm = dot3(thrust_I, rs.v_I) + dot3(act.applied.tau_B, rs.zeta_B);
    const Vec4Of<T> currents = motor_currents(truth_, act.w, act.w_sq);
    const T Pe = electrical_power(truth_, currents);

    SimState dx;
    dx.template segment<3>(sim_index::r) = d.r_dot;
    dx.template segment<3>(sim_index::v) = d.v_dot;
    dx.template segment<3>(sim_index::eta) = d.eta_dot;
    dx.template segment<3>(sim_index::zeta) = d.zeta_dot;
    dx.template segment<3>(sim_index::xi) = out.xi_dot;
    dx.template segment<3>(sim_index::xi_eta) = out.xi_eta_dot;
    dx.template segment<2>(sim_index::att_d) = cs.att_d_dot;
    dx.template segment<2>(sim_index::att_d_dot) = out.att_d_ddot;
    dx[sim_index::cost_tracking] = t * norm3(V3(ref.pos.cast<T>() - rs.r_I));
    dx[sim_index::cost_pm_sq] = Pm * Pm;
    dx[sim_index::cost_pe] = Pe;
    if constexpr (kLag) dx.template segment<4>(sim_index::rotor_w_sq) = rotor_dot;

    if (info) {
      info->y = y;
      info->ref = ref;
      info->out = out;
      info->act = act;
      info->currents = currents;
      info->Pm = Pm;
      info->Pe = Pe;
      if constexpr (kLag) info->rotor_target = rotor_target;
    }
    return dx;
  }

 public:
  /// The filter starts at the first command (docs/model.md, an assumption); the outer loop does not
  /// read the filter state, so one evaluation with a zero filter gives that command.
  void initialise_filter(SimState& x) const {
    StageInfo info;
    derivative(0.0, x, &info);
    x.template segment<2>(sim_index::att_d) = info.out.att_cmd;
    x.template segment<2>(sim_index::att_d_dot).setZero();
  }

  /// Rotor lag: the rotors start at the first command, like the filter (after it, so that
  /// the command is the one the filtered attitude gives).
  void initialise_rotors(SimState& x) const {
    if constexpr (kLag) {
      StageInfo info;
      derivative(0.0, x, &info);
      x.template segment<4>(sim_index::rotor_w_sq) = info.rotor_target;
    }
  }

 private:
  const SimSetup& s_;
  const Controller& c_;
  QuadParamsOf<T> truth_;
  PlantOf<T> plant_;
  const TaskReference& task_;
  bool feedforward_;
  V3 noise_r_ = V3::Zero();
  V3 noise_eta_ = V3::Zero();
  Mask noisy_attitude_{};
  bool delayed_ = false;
  bool speed_lag_ = false;
  T inv_tau_ = 0.0;
  T inv_tau_down_ = 0.0;
  MeasurementOf<T> held_y_;
  EulerTrigOf<T> held_trig_{V3(V3::Zero())};
};


/// The running sums a run's summary is made of, scored at each grid sample from the state
/// before the step and the first stage's outputs. Lanes add only where `active` is set (a
/// finished lane keeps what it had), so each lane sums exactly what its scalar run sums.
template <class T>
struct RunScore {
  Vec3Of<T> sq_pos = Vec3Of<T>::Zero(), sq_att = Vec3Of<T>::Zero();
  T sum_L_sq = 0.0, sum_i_sq = 0.0, peak_current = 0.0, peak_tilt = 0.0;
  CountOf<T> samples{}, infeasible{}, clipped{}, thrust_floor{}, tilt_limit{};

  template <class State>
  void add(const SimSetup& s, const State& x, const StageInfoOf<T>& info, const CostTermsOf<T>& Lt,
           MaskOf<T> active) {
    namespace ix = sim_index;
    const Vec3Of<T> eta = x.template segment<3>(ix::eta);
    const Vec3Of<T> eta_d(x[ix::att_d], x[ix::att_d + 1], T(info.ref.psi));
    const Vec3Of<T> e_pos = info.ref.pos.template cast<T>() - x.template segment<3>(ix::r);
    const Vec3Of<T> e_att = eta_d - eta;
    for (int i = 0; i < 3; ++i) {
      sq_pos[i] = select(active, T(sq_pos[i] + e_pos[i] * e_pos[i]), sq_pos[i]);
      sq_att[i] = select(active, T(sq_att[i] + e_att[i] * e_att[i]), sq_att[i]);
    }
    sum_L_sq = select(active, T(sum_L_sq + Lt.L * Lt.L), sum_L_sq);
    sum_i_sq = select(active, T(sum_i_sq + squared_norm4(info.currents)), sum_i_sq);
    peak_current = select(active, max_of(peak_current, max_coeff4(info.currents)), peak_current);
    peak_tilt = select(active, max_of(peak_tilt, max_of(abs_of(eta[0]), abs_of(eta[1]))),
                       peak_tilt);
    count_if(infeasible, active && info.act.out_of_range);
    if (s.actuator == ActuatorMode::Clipped) count_if(clipped, active && info.act.out_of_range);
    count_if(thrust_floor, active && info.out.thrust_floor_active);
    count_if(tilt_limit, active && info.out.tilt_limit_active);
    count_if(samples, active);
  }

  /// Lane i as a one-run score.
  RunScore<double> lane_score(int i) const {
    RunScore<double> r;
    for (int k = 0; k < 3; ++k) {
      r.sq_pos[k] = lane(sq_pos[k], i);
      r.sq_att[k] = lane(sq_att[k], i);
    }
    r.sum_L_sq = lane(sum_L_sq, i);
    r.sum_i_sq = lane(sum_i_sq, i);
    r.peak_current = lane(peak_current, i);
    r.peak_tilt = lane(peak_tilt, i);
    r.samples = lane(samples, i);
    r.infeasible = lane(infeasible, i);
    r.clipped = lane(clipped, i);
    r.thrust_floor = lane(thrust_floor, i);
    r.tilt_limit = lane(tilt_limit, i);
    return r;
  }
};

/// Where a run stopped: at t_end with `status`, the cost integrals of the state it stopped in
/// and its step count.
struct RunEnd {
  RunStatus status = RunStatus::Completed;
  double t_end = 0.0;
  CostIntegrals integrals;
  long steps = 0;
};

/// The summary of one run from its score and its end (both paths finish a run here).
RunSummary finish_run(const SimSetup& s, const RunScore<double>& score, const RunEnd& end,
                      double Ts, double pe_hover, long dp45_evals);

/// The divergence rule on the grid, before the step (docs/model.md#divergence), lane by lane:
/// Completed where the run goes on.
template <class T, class State>
inline void divergence_status(const SimSetup& s, const State& x, const Reference& ref,
                              MaskOf<T>& nonfinite, MaskOf<T>& tilt, MaskOf<T>& position) {
  namespace ix = sim_index;
  if constexpr (std::is_same_v<T, double>) {
    // A sum is finite only if every term is: one reduction instead of a check per element,
    // with the full check only when the sum is not finite (it may have overflowed).
    nonfinite = !std::isfinite(x.sum()) && !x.allFinite();
  } else {
    MaskOf<T> finite = finite_of(x[0]);
    for (int i = 1; i < x.size(); ++i) finite = finite && finite_of(x[i]);
    nonfinite = !finite;
  }
  const T max_tilt(s.divergence.max_tilt);
  tilt = abs_of(x[ix::eta]) > max_tilt || abs_of(x[ix::eta + 1]) > max_tilt;
  position = norm3(Vec3Of<T>(ref.pos.template cast<T>() - x.template segment<3>(ix::r))) >
             T(s.divergence.max_position_error);
}

}  // namespace quadtune
