#pragma once
// Every field of two run summaries, compared exactly (wall time aside): what "the same run"
// means in the tests of the setup/sample split and of the plant effects.
#include <gtest/gtest.h>

#include "core/simulation.hpp"

namespace quadtune::testing {

inline void expect_same_run(const RunSummary& a, const RunSummary& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.sentence, b.sentence);
  EXPECT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.t_end, b.t_end);
  EXPECT_EQ(a.Ts, b.Ts);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.rms_pos, b.rms_pos);
  EXPECT_EQ(a.rms_att, b.rms_att);
  EXPECT_EQ(a.terms.L, b.terms.L);
  EXPECT_EQ(a.terms.tracking, b.terms.tracking);
  EXPECT_EQ(a.terms.mechanical, b.terms.mechanical);
  EXPECT_EQ(a.terms.electrical, b.terms.electrical);
  EXPECT_EQ(a.L_rms, b.L_rms);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.peak_current, b.peak_current);
  EXPECT_EQ(a.peak_tilt, b.peak_tilt);
  EXPECT_EQ(a.rms_current, b.rms_current);
  EXPECT_EQ(a.energy_J, b.energy_J);
  EXPECT_EQ(a.pe_hover, b.pe_hover);
  EXPECT_EQ(a.infeasible_samples, b.infeasible_samples);
  EXPECT_EQ(a.clipped_samples, b.clipped_samples);
  EXPECT_EQ(a.thrust_floor_samples, b.thrust_floor_samples);
  EXPECT_EQ(a.tilt_limit_samples, b.tilt_limit_samples);
  EXPECT_EQ(a.solver_evaluations, b.solver_evaluations);
}

}  // namespace quadtune::testing
