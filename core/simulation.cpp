#include "core/simulation.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/controllers/any_controller.hpp"
#include "core/dryden_turbulence.hpp"
#include "core/gain_set.hpp"
#include "core/integrators/bs3.hpp"
#include "core/integrators/dp45.hpp"
#include "core/integrators/rk4.hpp"
#include "core/kinematics.hpp"
#include "core/motor.hpp"
#include "core/plant.hpp"
#include "core/rng.hpp"
#include "core/rotor_lag.hpp"

namespace quadtune {

namespace {

namespace ix = sim_index;

// A fixed key so the noise stream of a scenario seed never coincides with other streams.
constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"

/// What one right-hand-side evaluation knows besides the derivative; filled only when the
/// caller records or scores the sample.
struct StageInfo {
  Measurement y;
  Reference ref;
  ControllerOutput out;
  ActuatorOutput act;
  Vec4 currents = Vec4::Zero();
  double Pm = 0.0, Pe = 0.0;
  Vec4 rotor_target = Vec4::Zero();  ///< rotor lag: the w^2 the rotors are driven toward
};

/// kLag: the rotor lag's four states are part of the ODE (a different state size, so a
/// different instantiation: the run without them is today's code, unchanged).
template <class Controller, bool kLag>
class ClosedLoop {
 public:
  using SimState = StateVec<kLag ? ix::size_rotor_lag : ix::size>;

  ClosedLoop(const SimSetup& s, const PlantSample& sample, const Controller& c)
      : s_(s),
        c_(c),
        truth_(sample.truth),
        plant_(truth_, PlantOptions{s.terms.drag, s.terms.gyroscopic,
                                    s.terms.drag ? sample.wind_I : Vec3::Zero()}),
        task_(*s.reference),
        feedforward_(s.feedforward == FeedForward::Full),
        delayed_(s.terms.delay),
        inv_tau_(kLag ? 1.0 / sample.rotor_time_constant : 0.0) {}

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
  void set_noise(const Vec3& r, const Vec3& eta) {
    noise_r_ = r;
    noise_eta_ = eta;
    noisy_attitude_ = !eta.isZero(0.0);
  }

  /// Measurement delay: the controller sees this past grid state (with the noise held now)
  /// at every stage of the coming step (docs/model.md#measurement-delay).
  void hold_measurement(const RigidState& past) {
    const EulerTrig trig(past.eta);
    held_y_.r_I = past.r_I + noise_r_;
    held_y_.v_I = past.v_I;
    held_y_.eta = past.eta + noise_eta_;
    held_y_.zeta_B = past.zeta_B;
    held_y_.eta_dot = euler_rates(trig, past.zeta_B);
    held_trig_ = EulerTrig(held_y_.eta);
  }

  /// Turbulence: the wind the drag model sees over the coming step.
  void set_wind(const Vec3& wind_I) { plant_.set_wind(wind_I); }

  SimState derivative(double t, const SimState& x, StageInfo* info) const {
    return derivative(t, reference(t), x, info);
  }

  /// The same with the reference at t already sampled (the grid stage shares it with the
  /// divergence check).
  SimState derivative(double t, const Reference& ref, const SimState& x, StageInfo* info) const {
    RigidState rs;
    rs.r_I = x.template segment<3>(ix::r);
    rs.v_I = x.template segment<3>(ix::v);
    rs.eta = x.template segment<3>(ix::eta);
    rs.zeta_B = x.template segment<3>(ix::zeta);

    ControllerState cs;
    cs.xi = x.template segment<3>(ix::xi);
    cs.xi_eta = x.template segment<3>(ix::xi_eta);
    cs.att_d = x.template segment<2>(ix::att_d);
    cs.att_d_dot = x.template segment<2>(ix::att_d_dot);

    // sin/cos of the true attitude once, for W^-1 zeta, the plant and the thrust axis.
    const EulerTrig trig(rs.eta);
    // Built whole (no default-initialised fields to overwrite); with a delay the controller
    // reads the held measurement instead.
    const Measurement y_now{rs.r_I + noise_r_, rs.v_I, rs.eta + noise_eta_, rs.zeta_B,
                            euler_rates(trig, rs.zeta_B)};
    const Measurement& y = delayed_ ? held_y_ : y_now;

    // Without noise the controller's sin/cos of y.eta are the truth's, already taken; with a
    // delay they were taken once for the step.
    const ControllerOutput out = delayed_          ? c_.compute(y, ref, cs, held_trig_)
                                 : noisy_attitude_ ? c_.compute(y, ref, cs)
                                                   : c_.compute(y, ref, cs, trig);
    ActuatorOutput act = actuate(truth_, s_.actuator, out.command);
    [[maybe_unused]] Vec4 rotor_target;
    [[maybe_unused]] Vec4 rotor_dot;
    if constexpr (kLag) {
      // The rotors are driven toward the commanded w^2 (unclipped in the ideal mode, as the
      // ideal mode applies the command itself; clipped in the clipped mode) and the plant
      // receives the wrench of the lagged w^2. Feasibility still judges the command.
      const Vec4 lag = x.template segment<4>(ix::rotor_w_sq);
      rotor_target = rotor_lag_target(truth_, s_.actuator, out.command, act);
      rotor_dot = rotor_lag_rate(rotor_target, lag, inv_tau_);
      apply_rotor_lag(truth_, s_.actuator, lag, act);
    }
    const RigidStateDerivative d = plant_.derivative(rs, act.applied, act.w, trig);

    const Vec3 thrust_I = thrust_axis_I(trig) * act.applied.F;
    const double Pm = thrust_I.dot(rs.v_I) + act.applied.tau_B.dot(rs.zeta_B);
    const Vec4 currents = motor_currents(truth_, act.w, act.w_sq);
    const double Pe = electrical_power(truth_, currents);

    SimState dx;
    dx.template segment<3>(ix::r) = d.r_dot;
    dx.template segment<3>(ix::v) = d.v_dot;
    dx.template segment<3>(ix::eta) = d.eta_dot;
    dx.template segment<3>(ix::zeta) = d.zeta_dot;
    dx.template segment<3>(ix::xi) = out.xi_dot;
    dx.template segment<3>(ix::xi_eta) = out.xi_eta_dot;
    dx.template segment<2>(ix::att_d) = cs.att_d_dot;
    dx.template segment<2>(ix::att_d_dot) = out.att_d_ddot;
    dx[ix::cost_tracking] = t * (ref.pos - rs.r_I).norm();
    dx[ix::cost_pm_sq] = Pm * Pm;
    dx[ix::cost_pe] = Pe;
    if constexpr (kLag) dx.template segment<4>(ix::rotor_w_sq) = rotor_dot;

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

  /// The filter starts at the first command (docs/model.md, an assumption); the outer loop does not
  /// read the filter state, so one evaluation with a zero filter gives that command.
  void initialise_filter(SimState& x) const {
    StageInfo info;
    derivative(0.0, x, &info);
    x.template segment<2>(ix::att_d) = info.out.att_cmd;
    x.template segment<2>(ix::att_d_dot).setZero();
  }

  /// Rotor lag: the rotors start at the first command, like the filter (after it, so that
  /// the command is the one the filtered attitude gives).
  void initialise_rotors(SimState& x) const {
    if constexpr (kLag) {
      StageInfo info;
      derivative(0.0, x, &info);
      x.template segment<4>(ix::rotor_w_sq) = info.rotor_target;
    }
  }

 private:
  const SimSetup& s_;
  const Controller& c_;
  QuadParams truth_;
  Plant plant_;
  const TaskReference& task_;
  bool feedforward_;
  Vec3 noise_r_ = Vec3::Zero();
  Vec3 noise_eta_ = Vec3::Zero();
  bool noisy_attitude_ = false;
  bool delayed_ = false;
  double inv_tau_ = 0.0;
  Measurement held_y_;
  EulerTrig held_trig_{Vec3::Zero()};
};

std::string sentence_for(RunStatus s, double t) {
  char buf[160];
  switch (s) {
    case RunStatus::Completed:
      std::snprintf(buf, sizeof buf, "completed the task (%.3f s)", t);
      break;
    case RunStatus::DivergedNonFinite:
      std::snprintf(buf, sizeof buf, "diverged at t = %.3f s: a state became NaN or infinite", t);
      break;
    case RunStatus::DivergedTilt:
      std::snprintf(buf, sizeof buf, "diverged at t = %.3f s: roll or pitch exceeded the tilt limit", t);
      break;
    case RunStatus::DivergedPosition:
      std::snprintf(buf, sizeof buf, "diverged at t = %.3f s: position error exceeded the limit", t);
      break;
    case RunStatus::SolverFailed:
      std::snprintf(buf, sizeof buf, "stopped at t = %.3f s: the adaptive solver could not meet its tolerance", t);
      break;
  }
  return buf;
}

template <class Controller, bool kLag>
RunSummary run(const SimSetup& s, const PlantSample& sample, const Controller& controller,
               SampleSink* sink) {
  const auto wall0 = std::chrono::steady_clock::now();
  using Loop = ClosedLoop<Controller, kLag>;
  using SimState = typename Loop::SimState;
  Loop loop(s, sample, controller);
  const double Ts = loop.duration();
  const double h = s.step;
  const long N = std::lround(Ts / h);
  const double pe_hover = hover_electrical_power(s.nominal);
  const bool noisy = s.terms.noise && sample.noise_variance > 0.0;
  const double noise_sd = std::sqrt(sample.noise_variance);
  Rng rng(derive_seed(sample.noise_seed, {kNoiseStream}));

  RunSummary sum;
  sum.Ts = Ts;
  sum.pe_hover = pe_hover;
  if (sink) sink->begin(N + 1);

  SimState x = SimState::Zero();
  // The start state, offset by the sample (zero offsets leave it exactly as it was).
  x.template segment<3>(ix::r) = sample.initial_position_offset;
  x.template segment<3>(ix::eta) = sample.initial_attitude_offset;
  long sensor_index = -1;
  auto update_noise = [&](long k) {
    if (!noisy) return;
    // A new sample each sensor period, held in between; drawn in a fixed channel order.
    const long j = static_cast<long>(std::floor(k * h / s.sensor_period + 1e-9));
    if (j == sensor_index) return;
    sensor_index = j;
    Vec3 nr, ne;
    for (int i = 0; i < 3; ++i) nr[i] = noise_sd * rng.normal();
    for (int i = 0; i < 3; ++i) ne[i] = noise_sd * rng.normal();
    loop.set_noise(nr, ne);
  };

  // Measurement delay: the last D + 1 grid states in a ring sized once, before the loop; the
  // controller at step k sees state max(k - D, 0).
  const bool delayed = s.terms.delay;
  const long D = delayed ? s.delay_steps(sample) : 0;
  std::vector<RigidState> past(delayed ? static_cast<std::size_t>(D + 1) : 0);
  auto hold_measurement = [&](long k) {
    if (!delayed) return;
    RigidState& now = past[static_cast<std::size_t>(k % (D + 1))];
    now.r_I = x.template segment<3>(ix::r);
    now.v_I = x.template segment<3>(ix::v);
    now.eta = x.template segment<3>(ix::eta);
    now.zeta_B = x.template segment<3>(ix::zeta);
    loop.hold_measurement(past[static_cast<std::size_t>((k < D ? 0 : k - D) % (D + 1))]);
  };

  // Turbulence: one gust per grid sample, held over the step's stages.
  std::optional<DrydenTurbulence> gust;
  if (s.terms.turbulence && s.terms.drag) {
    gust.emplace(sample.turbulence_options(h));
    loop.set_wind(sample.wind_I + gust->gust_I());
  }

  update_noise(0);
  hold_measurement(0);
  loop.initialise_filter(x);
  loop.initialise_rotors(x);

  auto f = [&loop](double t, const SimState& xs) { return loop.derivative(t, xs, nullptr); };

  Vec3 sq_pos = Vec3::Zero(), sq_att = Vec3::Zero();
  double sum_L_sq = 0.0, sum_i_sq = 0.0;
  double dp45_h = h;
  long dp45_evals = 0;
  RunStatus status = RunStatus::Completed;
  double t_end = Ts;
  StageInfo info;

  for (long k = 0; k <= N; ++k) {
    const double t = static_cast<double>(k) * h;
    update_noise(k);
    if (gust && k > 0) {
      gust->step();
      loop.set_wind(sample.wind_I + gust->gust_I());
    }

    // Divergence is judged on the grid, before the step.
    const Reference ref_k = loop.reference(t);
    const Vec3 eta = x.template segment<3>(ix::eta);
    // A sum is finite only if every term is: one reduction instead of a check per element,
    // with the full check only when the sum is not finite (it may have overflowed).
    if (!std::isfinite(x.sum()) && !x.allFinite()) {
      status = RunStatus::DivergedNonFinite;
    } else if (std::abs(eta[0]) > s.divergence.max_tilt || std::abs(eta[1]) > s.divergence.max_tilt) {
      status = RunStatus::DivergedTilt;
    } else if ((ref_k.pos - x.template segment<3>(ix::r)).norm() > s.divergence.max_position_error) {
      status = RunStatus::DivergedPosition;
    }
    if (status != RunStatus::Completed) {
      t_end = t;
      break;
    }
    hold_measurement(k);

    const SimState k1 = loop.derivative(t, ref_k, x, &info);

    // Score the sample at t_k.
    const CostIntegrals I{x[ix::cost_tracking], x[ix::cost_pm_sq], x[ix::cost_pe]};
    const CostTerms Lt = cost_terms(s.cost, I, t, Ts, pe_hover);
    const Vec3 eta_d(x[ix::att_d], x[ix::att_d + 1], info.ref.psi);
    const Vec3 e_pos = info.ref.pos - x.template segment<3>(ix::r);
    const Vec3 e_att = eta_d - eta;
    sq_pos += e_pos.cwiseAbs2();
    sq_att += e_att.cwiseAbs2();
    sum_L_sq += Lt.L * Lt.L;
    sum_i_sq += info.currents.squaredNorm();
    sum.peak_current = std::max(sum.peak_current, info.currents.maxCoeff());
    sum.peak_tilt = std::max(sum.peak_tilt, std::max(std::abs(eta[0]), std::abs(eta[1])));
    if (info.act.out_of_range) {
      ++sum.infeasible_samples;
      if (s.actuator == ActuatorMode::Clipped) ++sum.clipped_samples;
    }
    if (info.out.thrust_floor_active) ++sum.thrust_floor_samples;
    if (info.out.tilt_limit_active) ++sum.tilt_limit_samples;
    ++sum.samples;

    if (sink) {
      Sample smp;
      smp.t = t;
      smp.x.r_I = x.template segment<3>(ix::r);
      smp.x.v_I = x.template segment<3>(ix::v);
      smp.x.eta = eta;
      smp.x.zeta_B = x.template segment<3>(ix::zeta);
      smp.y = info.y;
      smp.ref = info.ref;
      smp.eta_d = eta_d;
      smp.e_pos = e_pos;
      smp.e_att = e_att;
      smp.command = info.out.command;
      smp.applied = info.act.applied;
      smp.w = info.act.w;
      smp.currents = info.currents;
      smp.Pm = info.Pm;
      smp.Pe = info.Pe;
      smp.L = Lt;
      smp.out_of_range = info.act.out_of_range;
      smp.thrust_floor = info.out.thrust_floor_active;
      smp.tilt_limit = info.out.tilt_limit_active;
      sink->record(smp);
    }

    if (k == N) break;

    switch (s.method) {
      case IntegratorMethod::BS3:
        x = bs3_step(f, t, h, x, k1);
        break;
      case IntegratorMethod::RK4:
        x = rk4_step(f, t, h, x, k1);
        break;
      case IntegratorMethod::DP45: {
        Dp45Options o;
        o.rtol = s.dp45_rtol;
        o.atol = s.dp45_atol;
        o.h_max = h;
        Dp45Stats st;
        const bool ok = dp45_advance(f, t, t + h, x, dp45_h, o, st);
        dp45_evals += st.evaluations;
        if (!ok) status = RunStatus::SolverFailed;
        break;
      }
    }
    ++sum.steps;
    if (status != RunStatus::Completed) {
      t_end = t + h;
      break;
    }
  }

  const double n = static_cast<double>(std::max(sum.samples, 1L));
  sum.status = status;
  sum.diverged = status != RunStatus::Completed;
  sum.t_end = t_end;
  sum.sentence = sentence_for(status, t_end);
  sum.rms_pos = (sq_pos / n).cwiseSqrt();
  sum.rms_att = (sq_att / n).cwiseSqrt();
  sum.rms_current = std::sqrt(sum_i_sq / (4.0 * n));
  sum.energy_J = x[ix::cost_pe];
  const CostIntegrals I{x[ix::cost_tracking], x[ix::cost_pm_sq], x[ix::cost_pe]};
  sum.terms = cost_terms(s.cost, I, t_end, Ts, pe_hover);
  sum.L_rms = std::sqrt(sum_L_sq / n);
  if (sum.diverged) {
    const double p = divergence_penalty(s.divergence, t_end, Ts);
    sum.terms.L = p;
    sum.L_rms = p;
    sum.objective = p;
  } else {
    sum.objective = s.cost.objective == Objective::L ? sum.terms.L : sum.L_rms;
  }
  const long stage_evals = s.method == IntegratorMethod::BS3 ? 3 : 4;
  sum.solver_evaluations =
      s.method == IntegratorMethod::DP45 ? dp45_evals + sum.samples : stage_evals * sum.steps + 1;
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return sum;
}

}  // namespace

std::string_view run_status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Completed: return "completed";
    case RunStatus::DivergedNonFinite: return "diverged_nonfinite";
    case RunStatus::DivergedTilt: return "diverged_tilt";
    case RunStatus::DivergedPosition: return "diverged_position";
    case RunStatus::SolverFailed: return "solver_failed";
  }
  return "?";
}

RunSummary simulate(const SimSetup& setup, const PlantSample& sample,
                    const AnyController& controller, SampleSink* sink) {
  // The rotor lag changes the state's size: one instantiation each, chosen once per run.
  return std::visit(
      [&](const auto& c) {
        return setup.terms.rotor_lag ? run<std::decay_t<decltype(c)>, true>(setup, sample, c, sink)
                                     : run<std::decay_t<decltype(c)>, false>(setup, sample, c, sink);
      },
      controller);
}

RunSummary simulate(const Scenario& scenario, const GainSet& gains, SampleSink* sink) {
  const SimSetup setup = scenario.setup();  // validates
  const AnyController controller =
      make_controller(gains, ControllerContext{setup.nominal, setup.controller});
  return simulate(setup, scenario.sample(), controller, sink);
}

}  // namespace quadtune
