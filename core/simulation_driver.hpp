#pragma once
// The simulation's driver (docs/model.md#simulation): W runs of one setup advanced in lockstep
// through the closed loop of core/closed_loop.hpp, over the number type T of the controller —
// double for one run (simulate(), core/simulation.cpp: W = 1), Lanes<W> for W runs in the
// SIMD lanes of one thread (simulate_lanes(), the per-target kernels core/simd/lane_kernel_*.cpp).
// It is the one step loop: the sampling events and their zero-order holds (measurement noise
// per sensor period, the delayed measurement, the gust per grid sample), the divergence rule,
// retirement, the scoring of the grid samples (RunScore) and the summary (finish_run). Every
// per-run quantity is of type T, so lane i computes what its own run computes alone,
// operation for operation, and each lane's summary equals its scalar run's bit for bit.
//
// A lane that stops (diverges) keeps its summary's inputs as they were at that moment, is
// masked out of the scoring and runs on from the rest state, so it can neither produce NaNs
// nor slow the others; when every lane has stopped the batch ends. With W = 1 that is the
// scalar run's `break`.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/closed_loop.hpp"
#include "core/dryden_turbulence.hpp"
#include "core/integrators/bs3.hpp"
#include "core/integrators/dp45.hpp"
#include "core/integrators/rk4.hpp"
#include "core/lanes.hpp"
#include "core/motor.hpp"
#include "core/normal_stream.hpp"
#include "core/rng.hpp"
#include "core/simulation.hpp"
#include "core/stage_references.hpp"

namespace quadtune {
// Inside the lane types' namespace: each instruction set's kernel gets its own copy of every
// function here (core/lanes.hpp says why).
inline namespace QUADTUNE_LANE_ISA {
namespace driver {

namespace ix = sim_index;

/// Lane i of a fixed-size vector, as the scalar run's vector.
template <class T, int N>
Eigen::Matrix<double, N, 1> lane_of(const Eigen::Matrix<T, N, 1>& v, int i) {
  Eigen::Matrix<double, N, 1> r;
  for (int k = 0; k < N; ++k) r[k] = lane(v[k], i);
  return r;
}
template <class T>
Wrench lane_of(const WrenchOf<T>& w, int i) {
  return Wrench{lane(w.F, i), lane_of(w.tau_B, i)};
}

/// The sample a sink receives at grid time t, for lane i.
template <class State, class Info, class Terms>
Sample lane_sample(double t, const State& x, const Info& info, const Terms& Lt, int i) {
  using T = typename State::Scalar;
  Sample smp;
  smp.t = t;
  const Vec3 r = lane_of(Vec3Of<T>(x.template segment<3>(ix::r)), i);
  const Vec3 eta = lane_of(Vec3Of<T>(x.template segment<3>(ix::eta)), i);
  smp.x.r_I = r;
  smp.x.v_I = lane_of(Vec3Of<T>(x.template segment<3>(ix::v)), i);
  smp.x.eta = eta;
  smp.x.zeta_B = lane_of(Vec3Of<T>(x.template segment<3>(ix::zeta)), i);
  smp.y = Measurement{lane_of(info.y.r_I, i), lane_of(info.y.v_I, i), lane_of(info.y.eta, i),
                      lane_of(info.y.zeta_B, i), lane_of(info.y.eta_dot, i)};
  smp.ref = info.ref;
  smp.eta_d = Vec3(lane(x[ix::att_d], i), lane(x[ix::att_d + 1], i), info.ref.psi);
  smp.e_pos = info.ref.pos - r;
  smp.e_att = smp.eta_d - eta;
  smp.command = lane_of(info.out.command, i);
  smp.applied = lane_of(info.act.applied, i);
  smp.w = lane_of(info.act.w, i);
  smp.currents = lane_of(info.currents, i);
  smp.Pm = lane(info.Pm, i);
  smp.Pe = lane(info.Pe, i);
  smp.L = CostTerms{lane(Lt.tracking, i), lane(Lt.mechanical, i), lane(Lt.electrical, i),
                    lane(Lt.L, i)};
  smp.out_of_range = lane(info.act.out_of_range, i);
  smp.thrust_floor = lane(info.out.thrust_floor_active, i);
  smp.tilt_limit = lane(info.out.tilt_limit_active, i);
  return smp;
}

// A fixed key so the noise stream of a scenario seed never coincides with other streams.
inline constexpr std::uint64_t kNoiseStream = 0x6E6F697365ull;  // "noise"

/// Measurement noise (docs/model.md#measurement-noise): each run its own stream, a new sample
/// each sensor period, held in between; three normal pairs per period (x y, z phi, theta psi),
/// drawn in the lanes (core/normal_stream.hpp).
template <class T>
class NoiseDraws {
 public:
  static constexpr int W = lane_count<T>;

  NoiseDraws(const SimSetup& s, const PlantSample* const* samples) {
    for (int i = 0; i < W; ++i) {
      stream_.seed_lane(i, derive_seed(samples[i]->noise_seed, {kNoiseStream}));
      const bool noisy = s.terms.noise && samples[i]->noise_variance > 0.0;
      // A lane without noise gets exactly zero (a standard deviation of 0 would give -0 for a
      // negative draw, which is not the noise-free run's +0).
      set_lane(sd_, i, noisy ? std::sqrt(samples[i]->noise_variance) : 0.0);
      set_lane(noisy_, i, noisy);
      any_ = any_ || noisy;
    }
  }

  bool any() const { return any_; }

  /// The next period's position and attitude noise (zero in lanes without noise).
  void draw(Vec3Of<T>& r, Vec3Of<T>& eta) {
    T n[6];
    for (int c = 0; c < 6; c += 2) stream_.normal_pair(n[c], n[c + 1]);
    const T zero(0.0);
    for (int c = 0; c < 3; ++c) {
      r[c] = select(noisy_, T(sd_ * n[c]), zero);
      eta[c] = select(noisy_, T(sd_ * n[3 + c]), zero);
    }
  }

 private:
  NormalStreamOf<T> stream_;
  T sd_ = 0.0;
  MaskOf<T> noisy_{};
  bool any_ = false;
};

/// Measurement delay (docs/model.md#measurement-delay): the last grid states in a ring sized
/// once, before the loop, for the longest delay of the batch; the controller at step k sees
/// lane i's state max(k - D_i, 0).
template <class T>
class DelayRing {
 public:
  static constexpr int W = lane_count<T>;

  DelayRing(const SimSetup& s, const PlantSample* const* samples) : on_(s.terms.delay) {
    if (!on_) return;
    long longest = 0;
    for (int i = 0; i < W; ++i) {
      delay_[i] = s.delay_steps(*samples[i]);
      longest = std::max(longest, delay_[i]);
    }
    past_.resize(static_cast<std::size_t>(longest + 1));
  }

  bool on() const { return on_; }

  /// Stores grid state k and returns what each lane's controller sees over the coming step.
  template <class State>
  const RigidStateOf<T>& hold(long k, const State& x) {
    const long R = static_cast<long>(past_.size());
    RigidStateOf<T>& now = past_[static_cast<std::size_t>(k % R)];
    now.r_I = x.template segment<3>(ix::r);
    now.v_I = x.template segment<3>(ix::v);
    now.eta = x.template segment<3>(ix::eta);
    now.zeta_B = x.template segment<3>(ix::zeta);
    if constexpr (W == 1) {
      return past_[static_cast<std::size_t>((k < delay_[0] ? 0 : k - delay_[0]) % R)];
    } else {
      for (int i = 0; i < W; ++i) {
        const RigidStateOf<T>& p =
            past_[static_cast<std::size_t>((k < delay_[i] ? 0 : k - delay_[i]) % R)];
        for (int c = 0; c < 3; ++c) {
          set_lane(seen_.r_I[c], i, lane(p.r_I[c], i));
          set_lane(seen_.v_I[c], i, lane(p.v_I[c], i));
          set_lane(seen_.eta[c], i, lane(p.eta[c], i));
          set_lane(seen_.zeta_B[c], i, lane(p.zeta_B[c], i));
        }
      }
      return seen_;
    }
  }

 private:
  bool on_;
  std::array<long, W> delay_{};
  std::vector<RigidStateOf<T>> past_;
  RigidStateOf<T> seen_;
};

/// Dryden turbulence (docs/model.md#dryden-turbulence): one gust per grid sample per run,
/// added to the run's mean wind and held over the step's stages; each lane its own filter and
/// streams (core/dryden_turbulence.hpp).
template <class T>
class Gusts {
 public:
  static constexpr int W = lane_count<T>;

  Gusts(const SimSetup& s, const PlantSample* const* samples)
      : on_(s.terms.turbulence && s.terms.drag) {
    if (!on_) return;
    DrydenOptions options[W];  // a plain array: no container instantiated in the kernels
    for (int i = 0; i < W; ++i) {
      options[i] = samples[i]->turbulence_options(s.step);
      for (int c = 0; c < 3; ++c) set_lane(mean_[c], i, samples[i]->wind_I[c]);
    }
    gust_.emplace(options);
  }

  bool on() const { return on_; }
  void step() { gust_->step(); }
  /// The wind the drag model sees now.
  Vec3Of<T> wind() const { return mean_ + gust_->gust_I(); }

 private:
  bool on_;
  std::optional<DrydenTurbulenceOf<T>> gust_;
  Vec3Of<T> mean_ = Vec3Of<T>::Zero();
};

/// Runs samples[i] with lane i of `controller` into out[i], for i < n (lanes n..W-1 repeat
/// lane 0 and are discarded). truth holds each lane's true vehicle; sinks[i] (may be null)
/// receives lane i's grid samples.
template <class Controller, bool kLag>
void drive(const SimSetup& s, const Controller& controller,
           const QuadParamsOf<typename Controller::Number>& truth,
           const PlantSample* const* samples, SampleSink* const* sinks, int n, RunSummary* out) {
  using T = typename Controller::Number;
  constexpr int W = lane_count<T>;
  using Mask = MaskOf<T>;
  using Loop = ClosedLoop<Controller, kLag>;
  using SimState = typename Loop::SimState;
  const auto wall0 = std::chrono::steady_clock::now();

  Vec3Of<T> wind;
  T inv_tau(0.0), inv_tau_down(0.0);
  for (int i = 0; i < W; ++i) {
    for (int c = 0; c < 3; ++c) set_lane(wind[c], i, samples[i]->wind_I[c]);
    if constexpr (kLag) {
      set_lane(inv_tau, i, 1.0 / samples[i]->rotor_time_constant);
      set_lane(inv_tau_down, i, 1.0 / samples[i]->rotor_time_constant_slowing());
    }
  }
  Loop loop(s, truth, wind, inv_tau, inv_tau_down, controller);
  const double Ts = loop.duration();
  const double h = s.step;
  const long N = std::lround(Ts / h);
  const double pe_hover = hover_electrical_power(s.nominal);

  NoiseDraws<T> noise(s, samples);
  long sensor_index = -1;
  auto update_noise = [&](long k) {
    if (!noise.any()) return;
    const long j = static_cast<long>(std::floor(k * h / s.sensor_period + 1e-9));
    if (j == sensor_index) return;
    sensor_index = j;
    Vec3Of<T> nr, ne;
    noise.draw(nr, ne);
    loop.set_noise(nr, ne);
  };
  DelayRing<T> delay(s, samples);
  Gusts<T> gusts(s, samples);
  if (gusts.on()) loop.set_wind(gusts.wind());

  SimState x = SimState::Zero();
  // The start state, offset by the sample (zero offsets leave it exactly as it was).
  for (int i = 0; i < W; ++i) {
    for (int c = 0; c < 3; ++c) {
      set_lane(x[ix::r + c], i, samples[i]->initial_position_offset[c]);
      set_lane(x[ix::eta + c], i, samples[i]->initial_attitude_offset[c]);
    }
  }
  bool any_sink = false;
  for (int i = 0; i < n; ++i) {
    if (!sinks[i]) continue;
    any_sink = true;
    sinks[i]->begin(N + 1);
  }
  update_noise(0);
  if (delay.on()) loop.hold_measurement(delay.hold(0, x));
  loop.initialise_filter(x);
  loop.initialise_rotors(x);

  // The reference at the stage times: from the setup's shared table when it has one (a tuning
  // job's cases, core/stage_references.hpp), else evaluated here; the same values.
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
  double dp45_h = h;
  long dp45_evals = 0;

  // Lane i's end as the state is now: where and why it stopped, its integrals and steps.
  auto record_end = [&](int i, RunStatus status, double t) {
    end[i].status = status;
    end[i].t_end = t;
    end[i].integrals =
        CostIntegrals{lane(x[ix::cost_tracking], i), lane(x[ix::cost_pm_sq], i), lane(x[ix::cost_pe], i)};
    end[i].steps = lane(steps, i);
  };
  auto stop_lane = [&](int i, RunStatus status, double t) {
    record_end(i, status, t);
    set_lane(active, i, false);
    for (int j = 0; j < x.size(); ++j) set_lane(x[j], i, 0.0);  // the rest state
  };
  auto none_active = [&] {
    for (int i = 0; i < n; ++i)
      if (lane(active, i)) return false;
    return true;
  };

  for (long k = 0; k <= N; ++k) {
    const double t = static_cast<double>(k) * h;
    update_noise(k);
    if (gusts.on() && k > 0) {
      gusts.step();
      loop.set_wind(gusts.wind());
    }

    // Divergence is judged on the grid, before the step.
    const Reference ref_k = table ? table->grid(k) : loop.reference(t);
    table_step = k;
    table_stage = 0;
    Mask nonfinite{}, tilt{}, position{};
    divergence_status<T>(s, x, ref_k, nonfinite, tilt, position);
    const Mask stop = active && (nonfinite || tilt || position);
    if (any(stop)) {
      for (int i = 0; i < W; ++i) {
        if (!lane(stop, i)) continue;
        stop_lane(i,
                  lane(nonfinite, i) ? RunStatus::DivergedNonFinite
                  : lane(tilt, i)    ? RunStatus::DivergedTilt
                                     : RunStatus::DivergedPosition,
                  t);
      }
      if (none_active()) break;
    }
    if (delay.on()) loop.hold_measurement(delay.hold(k, x));

    const SimState k1 = loop.derivative(t, ref_k, x, &info);
    // Score the sample at t_k.
    const CostIntegralsOf<T> I{x[ix::cost_tracking], x[ix::cost_pm_sq], x[ix::cost_pe]};
    const CostTermsOf<T> Lt = cost_terms(s.cost, I, t, Ts, pe_hover);
    score.add(s, x, info, Lt, active);
    if (any_sink) {
      for (int i = 0; i < n; ++i)
        if (sinks[i] && lane(active, i)) sinks[i]->record(lane_sample(t, x, info, Lt, i));
    }

    if (k == N) break;
    if (s.method == IntegratorMethod::DP45) {
      // Step control is per run: the lanes refuse DP45 (lanes_unsupported), so this is W = 1.
      if constexpr (W == 1) {
        Dp45Options o;
        o.rtol = s.dp45_rtol;
        o.atol = s.dp45_atol;
        o.h_max = h;
        Dp45Stats st;
        const bool ok = dp45_advance(f, t, t + h, x, dp45_h, o, st);
        dp45_evals += st.evaluations;
        count_if(steps, active);
        if (!ok) {
          stop_lane(0, RunStatus::SolverFailed, t + h);
          break;
        }
      }
      continue;
    }
    x = s.method == IntegratorMethod::RK4 ? rk4_step(f, t, h, x, k1) : bs3_step(f, t, h, x, k1);
    count_if(steps, active);
  }

  for (int i = 0; i < W; ++i) {
    if (lane(active, i)) record_end(i, RunStatus::Completed, Ts);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (int i = 0; i < n; ++i) {
    out[i] = finish_run(s, score.lane_score(i), end[i], Ts, pe_hover, dp45_evals);
    out[i].wall_s = wall / n;  // a batch's time, shared
  }
}

}  // namespace driver
}  // namespace QUADTUNE_LANE_ISA
}  // namespace quadtune
