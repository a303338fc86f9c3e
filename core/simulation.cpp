#include "core/simulation.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/controllers/any_controller.hpp"
#include "core/simulation_driver.hpp"

namespace quadtune {

namespace {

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
  // One run is one lane of the driver (core/simulation_driver.hpp).
  const PlantSample* samples[1] = {&sample};
  SampleSink* sinks[1] = {sink};
  RunSummary sum;
  driver::drive<Controller, kLag>(s, controller, sample.truth, samples, sinks, 1, &sum);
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


}  // namespace quadtune
