#pragma once
// A px4 job's scenario case: the airframe a draw made and the run's options (task, duration,
// wind, delay). The evaluation seam runs it with a candidate's cascade settings and scores it
// as every run is scored (docs/px4.md#tuning-jobs): the objective is the run's L, a diverged run
// costs the divergence penalty, and the allocator's saturation fraction, the peak tilt and the
// peak motor current are what [constraints] limit.
#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/px4_run.hpp"
#include "core/sim_setup.hpp"
#include "core/simulation.hpp"

namespace quadtune {

struct Px4Case {
  px4::Airframe airframe;
  px4::RunOptions run;
};

/// The run as the tuner's reports read runs: terms = (J_track, P_wrench_rms, P_copper_mean), L,
/// objective = L (or the divergence penalty), t_end = the time flown, peak tilt and current,
/// infeasible_samples / samples = the allocator's saturated allocations / allocations.
[[nodiscard]] RunSummary px4_run_summary(const px4::Px4Metrics& m, const Px4Case& c, const DivergenceOptions& d);

/// One run of the case with a candidate's settings, summarised.
[[nodiscard]] RunSummary run_px4_case(const px4::CascadeSettings& settings, const Px4Case& c,
                                      const DivergenceOptions& d);

}  // namespace quadtune
