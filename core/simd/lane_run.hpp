#pragma once
// The lane path's driver (docs/model.md#simulations-in-lanes): W runs of one setup advanced
// in lockstep through the closed loop of core/closed_loop.hpp with T = Lanes<W>. It repeats
// the scalar driver (core/simulation.cpp) step for step — the same noise draws per lane, the
// same divergence rule, the same scoring (RunScore) and the same summary (finish_run) — for
// the setups lanes_support() accepts. A lane that stops (diverges) keeps its summary's inputs
// as they were at that moment, is masked out of the scoring and runs on from the rest state,
// so it can neither produce NaNs nor slow the others; when every lane has stopped the batch
// ends.
//
// Only core/simd/lane_kernel.hpp includes this (each per-target kernel instantiates the driver
// per controller).
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "core/closed_loop.hpp"
#include "core/integrators/bs3.hpp"
#include "core/integrators/rk4.hpp"
#include "core/motor.hpp"
#include "core/rng.hpp"
#include "core/simd/lanes.hpp"
#include "core/simulation.hpp"
#include "core/stage_references.hpp"

namespace quadtune::lanes_detail {

/// Lane i of a fixed-size vector of lanes, as the scalar path's vector.
template <class T, int N>
Eigen::Matrix<double, N, 1> lane_of(const Eigen::Matrix<T, N, 1>& v, int i) {
  Eigen::Matrix<double, N, 1> r;
  for (int k = 0; k < N; ++k) r[k] = v[k][i];
  return r;
}
template <class T>
Wrench lane_of(const WrenchOf<T>& w, int i) {
  return Wrench{w.F[i], lane_of(w.tau_B, i)};
}

/// The sample simulate() hands its sink at this step, for lane i (the same expressions on
/// that lane's numbers, so the same bits).
template <class State, class Info, class Terms>
Sample lane_sample(double t, const State& x, const Info& info, const Terms& Lt, int i) {
  namespace ix = sim_index;
  Sample smp;
  smp.t = t;
  const Vec3 r = lane_of(Vec3Of<typename State::Scalar>(x.template segment<3>(ix::r)), i);
  const Vec3 eta = lane_of(Vec3Of<typename State::Scalar>(x.template segment<3>(ix::eta)), i);
  smp.x.r_I = r;
  smp.x.v_I = lane_of(Vec3Of<typename State::Scalar>(x.template segment<3>(ix::v)), i);
  smp.x.eta = eta;
  smp.x.zeta_B = lane_of(Vec3Of<typename State::Scalar>(x.template segment<3>(ix::zeta)), i);
  smp.y = Measurement{lane_of(info.y.r_I, i), lane_of(info.y.v_I, i), lane_of(info.y.eta, i),
                      lane_of(info.y.zeta_B, i), lane_of(info.y.eta_dot, i)};
  smp.ref = info.ref;
  smp.eta_d = Vec3(x[ix::att_d][i], x[ix::att_d + 1][i], info.ref.psi);
  smp.e_pos = info.ref.pos - r;
  smp.e_att = smp.eta_d - eta;
  smp.command = lane_of(info.out.command, i);
  smp.applied = lane_of(info.act.applied, i);
  smp.w = lane_of(info.act.w, i);
  smp.currents = lane_of(info.currents, i);
  smp.Pm = info.Pm[i];
  smp.Pe = info.Pe[i];
  smp.L = CostTerms{Lt.tracking[i], Lt.mechanical[i], Lt.electrical[i], Lt.L[i]};
  smp.out_of_range = info.act.out_of_range[i];
  smp.thrust_floor = info.out.thrust_floor_active[i];
  smp.tilt_limit = info.out.tilt_limit_active[i];
  return smp;
}

// The scalar path's noise stream key (core/simulation.cpp): each lane draws its run's stream.
inline constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"

/// samples[i], sinks[i] and out[i] for i < n; lanes n..W-1 repeat lane 0 and are discarded.
/// sinks[i] (may be null) receives lane i's samples as simulate() would hand them.
template <class LaneController>
void run_lanes(const SimSetup& s, const LaneController& controller,
               const QuadParamsOf<typename LaneController::Number>& truth,
               const PlantSample* const* samples, SampleSink* const* sinks, int n,
               RunSummary* out) {
  using T = typename LaneController::Number;
  constexpr int W = T::width;
  using Mask = MaskOf<T>;
  using Loop = ClosedLoop<LaneController, false>;
  using SimState = typename Loop::SimState;
  namespace ix = sim_index;
  const auto wall0 = std::chrono::steady_clock::now();

  Vec3Of<T> wind;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < W; ++i) wind[c].set(i, samples[i]->wind_I[c]);
  Loop loop(s, truth, wind, T(0.0), controller);
  const double Ts = loop.duration();
  const double h = s.step;
  const long N = std::lround(Ts / h);
  const double pe_hover = hover_electrical_power(s.nominal);

  // Noise: each lane its own stream, drawn in the scalar path's channel order.
  std::array<Rng, W> rng;
  std::array<double, W> noise_sd{};
  std::array<bool, W> noisy{};
  bool any_noisy = false;
  for (int i = 0; i < W; ++i) {
    rng[i] = Rng(derive_seed(samples[i]->noise_seed, {kNoiseStream}));
    noisy[i] = s.terms.noise && samples[i]->noise_variance > 0.0;
    noise_sd[i] = std::sqrt(samples[i]->noise_variance);
    any_noisy = any_noisy || noisy[i];
  }
  long sensor_index = -1;
  auto update_noise = [&](long k) {
    if (!any_noisy) return;
    const long j = static_cast<long>(std::floor(k * h / s.sensor_period + 1e-9));
    if (j == sensor_index) return;
    sensor_index = j;
    Vec3Of<T> nr = Vec3Of<T>::Zero(), ne = Vec3Of<T>::Zero();
    for (int i = 0; i < W; ++i) {
      if (!noisy[i]) continue;
      for (int c = 0; c < 3; ++c) nr[c].set(i, noise_sd[i] * rng[i].normal());
      for (int c = 0; c < 3; ++c) ne[c].set(i, noise_sd[i] * rng[i].normal());
    }
    loop.set_noise(nr, ne);
  };

  SimState x = SimState::Zero();
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < W; ++i) {
      x[ix::r + c].set(i, samples[i]->initial_position_offset[c]);
      x[ix::eta + c].set(i, samples[i]->initial_attitude_offset[c]);
    }
  }
  bool any_sink = false;
  for (int i = 0; i < n; ++i) {
    if (!sinks[i]) continue;
    any_sink = true;
    sinks[i]->begin(N + 1);
  }
  update_noise(0);
  loop.initialise_filter(x);
  // The rest state a stopped lane runs on from.
  const SimState rest = SimState::Zero();

  // The reference at the stage times: shared by the lanes, and from the setup's table when it
  // has one (core/stage_references.hpp), as in the scalar driver.
  const StageReferences* table = StageReferences::for_run(s);
  long table_step = 0;
  int table_stage = 0;
  auto f = [&](double t, const SimState& xs) {
    if (table) return loop.derivative(t, table->stage(table_step, table_stage++), xs, nullptr);
    return loop.derivative(t, xs, nullptr);
  };

  RunScore<T> score;
  std::array<RunEnd, W> end{};
  CountOf<T> steps{};
  Mask active = T(0.0) == T(0.0);
  typename Loop::StageInfo info;

  auto stop_lane = [&](int i, RunStatus status, double t) {
    end[i].status = status;
    end[i].t_end = t;
    end[i].integrals = CostIntegrals{x[ix::cost_tracking][i], x[ix::cost_pm_sq][i],
                                     x[ix::cost_pe][i]};
    end[i].steps = steps[i];
    active.set(i, false);
    for (int j = 0; j < x.size(); ++j) x[j].set(i, rest[j][i]);
  };

  for (long k = 0; k <= N; ++k) {
    const double t = static_cast<double>(k) * h;
    update_noise(k);

    const Reference ref_k = table ? table->grid(k) : loop.reference(t);
    table_step = k;
    table_stage = 0;
    Mask nonfinite{}, tilt{}, position{};
    divergence_status<T>(s, x, ref_k, nonfinite, tilt, position);
    const Mask stop = active && (nonfinite || tilt || position);
    if (any(stop)) {
      for (int i = 0; i < W; ++i) {
        if (!stop[i]) continue;
        stop_lane(i,
                  nonfinite[i] ? RunStatus::DivergedNonFinite
                  : tilt[i]    ? RunStatus::DivergedTilt
                               : RunStatus::DivergedPosition,
                  t);
      }
      bool any_active = false;
      for (int i = 0; i < n; ++i) any_active = any_active || active[i];
      if (!any_active) break;
    }

    const SimState k1 = loop.derivative(t, ref_k, x, &info);
    const CostIntegralsOf<T> I{x[ix::cost_tracking], x[ix::cost_pm_sq], x[ix::cost_pe]};
    const CostTermsOf<T> Lt = cost_terms(s.cost, I, t, Ts, pe_hover);
    score.add(s, x, info, Lt, active);
    if (any_sink) {
      for (int i = 0; i < n; ++i)
        if (sinks[i] && active[i]) sinks[i]->record(lane_sample(t, x, info, Lt, i));
    }

    if (k == N) break;
    x = s.method == IntegratorMethod::RK4 ? rk4_step(f, t, h, x, k1) : bs3_step(f, t, h, x, k1);
    count_if(steps, active);
  }

  for (int i = 0; i < W; ++i) {
    if (!active[i]) continue;
    end[i].status = RunStatus::Completed;
    end[i].t_end = Ts;
    end[i].integrals = CostIntegrals{x[ix::cost_tracking][i], x[ix::cost_pm_sq][i],
                                     x[ix::cost_pe][i]};
    end[i].steps = steps[i];
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (int i = 0; i < n; ++i) {
    out[i] = finish_run(s, score.lane_score(i), end[i], Ts, pe_hover, 0);
    out[i].wall_s = wall / n;  // the batch's time, shared
  }
}

}  // namespace quadtune::lanes_detail
