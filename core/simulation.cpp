#include "core/simulation.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/closed_loop.hpp"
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
#include "core/stage_references.hpp"

namespace quadtune {

namespace {

namespace ix = sim_index;

// A fixed key so the noise stream of a scenario seed never coincides with other streams.
constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"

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
  Loop loop(s, sample.truth, sample.wind_I,
            kLag ? 1.0 / sample.rotor_time_constant : 0.0, controller);
  const double Ts = loop.duration();
  const double h = s.step;
  const long N = std::lround(Ts / h);
  const double pe_hover = hover_electrical_power(s.nominal);
  const bool noisy = s.terms.noise && sample.noise_variance > 0.0;
  const double noise_sd = std::sqrt(sample.noise_variance);
  Rng rng(derive_seed(sample.noise_seed, {kNoiseStream}));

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

  // The reference at the stage times: from the setup's shared table when it has one (a
  // tuning job's cases, core/stage_references.hpp), else evaluated here; the same values.
  const StageReferences* table = StageReferences::for_run(s);
  long table_step = 0;
  int table_stage = 0;
  auto f = [&](double t, const SimState& xs) {
    if (table) return loop.derivative(t, table->stage(table_step, table_stage++), xs, nullptr);
    return loop.derivative(t, xs, nullptr);
  };

  RunScore<double> score;
  double dp45_h = h;
  long dp45_evals = 0;
  RunEnd end;
  end.t_end = Ts;
  typename Loop::StageInfo info;

  for (long k = 0; k <= N; ++k) {
    const double t = static_cast<double>(k) * h;
    update_noise(k);
    if (gust && k > 0) {
      gust->step();
      loop.set_wind(sample.wind_I + gust->gust_I());
    }

    // Divergence is judged on the grid, before the step.
    const Reference ref_k = table ? table->grid(k) : loop.reference(t);
    table_step = k;
    table_stage = 0;
    bool nonfinite = false, tilt = false, position = false;
    divergence_status<double>(s, x, ref_k, nonfinite, tilt, position);
    end.status = nonfinite  ? RunStatus::DivergedNonFinite
                 : tilt     ? RunStatus::DivergedTilt
                 : position ? RunStatus::DivergedPosition
                            : RunStatus::Completed;
    if (end.status != RunStatus::Completed) {
      end.t_end = t;
      break;
    }
    hold_measurement(k);

    const SimState k1 = loop.derivative(t, ref_k, x, &info);

    // Score the sample at t_k.
    const CostIntegrals I{x[ix::cost_tracking], x[ix::cost_pm_sq], x[ix::cost_pe]};
    const CostTerms Lt = cost_terms(s.cost, I, t, Ts, pe_hover);
    score.add(s, x, info, Lt, true);

    if (sink) {
      const Vec3 eta = x.template segment<3>(ix::eta);
      Sample smp;
      smp.t = t;
      smp.x.r_I = x.template segment<3>(ix::r);
      smp.x.v_I = x.template segment<3>(ix::v);
      smp.x.eta = eta;
      smp.x.zeta_B = x.template segment<3>(ix::zeta);
      smp.y = info.y;
      smp.ref = info.ref;
      smp.eta_d = Vec3(x[ix::att_d], x[ix::att_d + 1], info.ref.psi);
      smp.e_pos = info.ref.pos - x.template segment<3>(ix::r);
      smp.e_att = smp.eta_d - eta;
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
        if (!ok) end.status = RunStatus::SolverFailed;
        break;
      }
    }
    ++end.steps;
    if (end.status != RunStatus::Completed) {
      end.t_end = t + h;
      break;
    }
  }

  end.integrals = CostIntegrals{x[ix::cost_tracking], x[ix::cost_pm_sq], x[ix::cost_pe]};
  RunSummary sum = finish_run(s, score, end, Ts, pe_hover, dp45_evals);
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return sum;
}

}  // namespace

RunSummary finish_run(const SimSetup& s, const RunScore<double>& score, const RunEnd& end,
                      double Ts, double pe_hover, long dp45_evals) {
  RunSummary sum;
  sum.Ts = Ts;
  sum.pe_hover = pe_hover;
  sum.steps = end.steps;
  sum.samples = score.samples;
  sum.peak_current = score.peak_current;
  sum.peak_tilt = score.peak_tilt;
  sum.infeasible_samples = score.infeasible;
  sum.clipped_samples = score.clipped;
  sum.thrust_floor_samples = score.thrust_floor;
  sum.tilt_limit_samples = score.tilt_limit;
  const double n = static_cast<double>(std::max(sum.samples, 1L));
  sum.status = end.status;
  sum.diverged = end.status != RunStatus::Completed;
  sum.t_end = end.t_end;
  sum.sentence = sentence_for(end.status, end.t_end);
  sum.rms_pos = (score.sq_pos / n).cwiseSqrt();
  sum.rms_att = (score.sq_att / n).cwiseSqrt();
  sum.rms_current = std::sqrt(score.sum_i_sq / (4.0 * n));
  sum.energy_J = end.integrals.pe;
  sum.terms = cost_terms(s.cost, end.integrals, end.t_end, Ts, pe_hover);
  sum.L_rms = std::sqrt(score.sum_L_sq / n);
  if (sum.diverged) {
    const double p = divergence_penalty(s.divergence, end.t_end, Ts);
    sum.terms.L = p;
    sum.L_rms = p;
    sum.objective = p;
  } else {
    sum.objective = s.cost.objective == Objective::L ? sum.terms.L : sum.L_rms;
  }
  const long stage_evals = s.method == IntegratorMethod::BS3 ? 3 : 4;
  sum.solver_evaluations =
      s.method == IntegratorMethod::DP45 ? dp45_evals + sum.samples : stage_evals * sum.steps + 1;
  return sum;
}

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

void SampleSink::begin(long samples) { (void)samples; }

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
