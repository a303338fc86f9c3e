#include "tuner/evaluation/px4_case.hpp"

#include <chrono>
#include <cmath>

#include "core/format.hpp"

namespace quadtune {

RunSummary px4_run_summary(const px4::Px4Metrics& m, const Px4Case& c, const DivergenceOptions& d) {
  RunSummary r;
  const double T = c.run.duration > 0.0 ? c.run.duration : px4::default_duration(c.run.task);
  r.Ts = T;
  r.t_end = m.T_flown;
  r.diverged = m.diverged;
  r.status = m.diverged ? RunStatus::DivergedPosition : RunStatus::Completed;
  r.sentence = m.diverged ? "diverged at t = " + format_number(m.T_flown) + " s (position error above " +
                                format_number(c.run.divergence_radius) + " m or a non-finite state)"
                          : "completed";
  r.steps = std::lround(m.T_flown / (c.run.step_us * 1e-6));
  // Allocations run at the rate loop; the fraction is what the reports and limits read.
  r.samples = 1000000;
  r.infeasible_samples = std::lround(m.alloc_saturated_frac * 1e6);
  r.terms.tracking = m.J_track;
  r.terms.mechanical = m.P_wrench_rms;
  r.terms.electrical = m.P_copper_mean;
  r.terms.L = m.L;
  r.rms_pos = Vec3(m.pos_rms, 0.0, 0.0);
  r.peak_tilt = m.peak_tilt;
  r.peak_current = m.peak_current;
  const double objective = m.diverged ? divergence_penalty(d, m.T_flown, T) : m.L;
  r.objective = objective;
  r.L_rms = objective;
  if (m.diverged) r.terms.L = objective;
  return r;
}

RunSummary run_px4_case(const px4::CascadeSettings& settings, const Px4Case& c, const DivergenceOptions& d) {
  const auto t0 = std::chrono::steady_clock::now();
  const px4::Px4Metrics m = px4::simulate_px4(c.airframe, settings, c.run);
  RunSummary r = px4_run_summary(m, c, d);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace quadtune
