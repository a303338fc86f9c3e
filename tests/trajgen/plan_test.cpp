#include "trajgen/plan.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

Waypoint wp(double t, Eigen::Vector4d pos, Eigen::Vector4d vel = Eigen::Vector4d::Zero(),
            Eigen::Vector4d acc = Eigen::Vector4d::Zero()) {
  Waypoint w;
  w.t = t;
  w.pos = pos;
  w.vel = vel;
  w.acc = acc;
  return w;
}

PlanSpec sample_spec() {
  PlanSpec s;
  s.waypoints = {
      wp(0.0, {0, 0, 0, 0}),
      wp(2.0, {1, 0.5, 1, 0.3}, {0.4, -0.2, 0.1, 0.05}, {0.1, 0.2, -0.3, 0.0}),
      wp(3.5, {1.5, 1, 1.2, -0.2}, {-0.3, 0.5, 0.0, -0.1}, {0.0, -0.4, 0.2, 0.1}),
      wp(6.0, {0, 0, 0.5, 0}),
  };
  return s;
}

double pos_axis(const Reference& r, int i) { return i < 3 ? r.pos[i] : r.psi; }
double vel_axis(const Reference& r, int i) { return i < 3 ? r.vel[i] : r.psi_dot; }
double acc_axis(const Reference& r, int i) { return i < 3 ? r.acc[i] : r.psi_ddot; }

TEST(PlanSpec, ValidSpecHasNoError) { EXPECT_EQ(sample_spec().validate(), std::nullopt); }

TEST(PlanSpec, ValidateNamesOutOfOrderTimes) {
  PlanSpec s = sample_spec();
  s.waypoints[1].t = 2.0;
  s.waypoints[2].t = 1.5;
  EXPECT_EQ(s.validate().value_or(""),
            "waypoints[2].t = 1.5: must be greater than waypoints[1].t = 2");
  s.waypoints[2].t = 2.0;  // equal times are no segment at all
  EXPECT_EQ(s.validate().value_or(""),
            "waypoints[2].t = 2: must be greater than waypoints[1].t = 2");
}

TEST(PlanSpec, ValidateNeedsTwoWaypoints) {
  PlanSpec s;  // the default (no waypoints) is deliberately not a plan
  EXPECT_EQ(s.validate().value_or(""),
            "waypoints: 0 given: a plan needs at least 2 (a start and an end)");
  s.waypoints = {wp(0.0, {1, 1, 1, 0})};
  EXPECT_EQ(s.validate().value_or(""),
            "waypoints: 1 given: a plan needs at least 2 (a start and an end)");
}

TEST(PlanSpec, ValidateRejectsNonFiniteValues) {
  PlanSpec s = sample_spec();
  s.waypoints[1].vel[2] = NAN;
  EXPECT_EQ(s.validate().value_or(""), "waypoints[1].vel[2] = nan: must be finite");
  s = sample_spec();
  s.waypoints[3].t = INFINITY;
  EXPECT_EQ(s.validate().value_or(""), "waypoints[3].t = inf: must be finite");
}

TEST(Plan, ConstructorThrowsTheValidateMessage) {
  PlanSpec s = sample_spec();
  s.waypoints[3].pos[3] = NAN;
  try {
    Plan p(s);
    FAIL() << "invalid plan accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "waypoints[3].pos[3] = nan: must be finite");
  }
}

TEST(Plan, PassesThroughEveryWaypointWithItsRates) {
  const PlanSpec s = sample_spec();
  const Plan plan(s);
  for (const Waypoint& w : s.waypoints) {
    const Reference r = plan.at(w.t);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(pos_axis(r, i), w.pos[i], 1e-12) << "t " << w.t << " axis " << i;
      // Outside the span the plan is at rest, so the end waypoints' rates are checked only
      // where they are inside (they are zero in the sample anyway).
      EXPECT_NEAR(vel_axis(r, i), w.vel[i], 1e-12) << "t " << w.t << " axis " << i;
      EXPECT_NEAR(acc_axis(r, i), w.acc[i], 1e-12) << "t " << w.t << " axis " << i;
    }
  }
}

TEST(Plan, IsC2AtJoints) {
  const Plan plan(sample_spec());
  const auto& segs = plan.pieces().segments();
  ASSERT_EQ(segs.size(), 3u);
  for (std::size_t k = 0; k + 1 < segs.size(); ++k) {
    for (std::size_t i = 0; i < 4; ++i) {
      const AxisSample left = segs[k].axes[i].eval(segs[k].t_end - segs[k].t_start);
      const AxisSample right = segs[k + 1].axes[i].eval(0.0);
      EXPECT_NEAR(left.q, right.q, 1e-12) << "joint " << k << " axis " << i;
      EXPECT_NEAR(left.v, right.v, 1e-12) << "joint " << k << " axis " << i;
      EXPECT_NEAR(left.a, right.a, 1e-12) << "joint " << k << " axis " << i;
    }
    // And through the public evaluation, from both sides of the joint.
    const double tj = segs[k].t_end, e = 1e-7;
    const Reference a = plan.at(tj - e), b = plan.at(tj + e);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(pos_axis(a, i), pos_axis(b, i), 1e-6);
      EXPECT_NEAR(vel_axis(a, i), vel_axis(b, i), 1e-5);
      EXPECT_NEAR(acc_axis(a, i), acc_axis(b, i), 1e-4);
    }
  }
}

TEST(Plan, DerivativesMatchFiniteDifferences) {
  const Plan plan(sample_spec());
  const double h = 1e-5;
  for (double t = 0.1; t < 6.0; t += 0.37) {
    const Reference m = plan.at(t - h), c = plan.at(t), p = plan.at(t + h);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(c.vel[i], (p.pos[i] - m.pos[i]) / (2 * h), 1e-6) << t;
      EXPECT_NEAR(c.acc[i], (p.vel[i] - m.vel[i]) / (2 * h), 1e-6) << t;
      EXPECT_NEAR(c.jerk[i], (p.acc[i] - m.acc[i]) / (2 * h), 1e-5) << t;
    }
    EXPECT_NEAR(c.psi_dot, (p.psi - m.psi) / (2 * h), 1e-6) << t;
    EXPECT_NEAR(c.psi_dddot, (p.psi_ddot - m.psi_ddot) / (2 * h), 1e-5) << t;
  }
}

TEST(Plan, UnsetRatesGiveRestToRestQuintics) {
  PlanSpec s;
  s.waypoints = {wp(1.0, {0, 0, 0, 0}), wp(4.0, {3, -1, 2, 0.5})};
  const Plan plan(s);
  const QuinticSegment x = QuinticSegment::rest_to_rest(3.0, 0.0, 3.0);
  for (double t = 1.0; t <= 4.0; t += 0.25) {
    EXPECT_NEAR(plan.at(t).pos.x(), x.eval(t - 1.0).q, 1e-12);
    EXPECT_NEAR(plan.at(t).vel.x(), x.eval(t - 1.0).v, 1e-12);
  }
}

TEST(Plan, JointTimeBelongsToTheSegmentEndingThere) {
  // Jerk jumps at a joint; the right-closed convention gives t_k to the earlier segment.
  const Plan plan(sample_spec());
  const auto& segs = plan.pieces().segments();
  const double tj = segs[0].t_end;
  EXPECT_EQ(plan.pieces().segment_index(tj), 0u);
  EXPECT_EQ(plan.pieces().segment_index(std::nextafter(tj, 10.0)), 1u);
  EXPECT_DOUBLE_EQ(plan.at(tj).jerk.x(), segs[0].axes[0].eval(tj - segs[0].t_start).j);
  EXPECT_NE(segs[0].axes[0].eval(tj).j, segs[1].axes[0].eval(0.0).j);
}

TEST(Plan, HoldsItsEndsAtRestOutsideItsSpan) {
  const Plan plan(sample_spec());
  const Reference before = plan.at(-1.0), after = plan.at(7.0);
  EXPECT_EQ(before.pos, Eigen::Vector3d(0, 0, 0));
  EXPECT_NEAR(after.pos.z(), 0.5, 1e-12);
  EXPECT_EQ(after.vel, Eigen::Vector3d::Zero());
  EXPECT_EQ(after.acc, Eigen::Vector3d::Zero());
  EXPECT_EQ(after.psi_dot, 0.0);
}

}  // namespace
}  // namespace quadtune
