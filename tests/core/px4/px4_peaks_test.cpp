// The peak tilt and peak motor current of a px4 run (docs/px4.md#one-run): the largest over the
// plant-step ends, which are the instants the sink sees after the first plus the final state.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/px4/airframe.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/params_file.hpp"
#include "core/px4/px4_run.hpp"

namespace quadtune::px4 {
namespace {

CascadeSettings x500_settings() {
  const ParamsFile file = read_params_file(std::string(QUADTUNE_SOURCE_DIR) + "/data/px4/x500-default.params");
  return cascade_settings(file.params);
}

// R(q)_22 as Eigen's toRotationMatrix computes it, and its angle.
double tilt_of(const Eigen::Vector4d& q) {
  const double tx = 2.0 * q[1], ty = 2.0 * q[2];
  return std::acos(std::fmax(1.0 - (tx * q[1] + ty * q[2]), -1.0));
}

double current_of(const Airframe& a, double omega) { return a.k_m * (a.k_T * omega * omega) / a.K_t; }

struct Peaks {
  double tilt = 0.0, current = 0.0;
};

// The peaks over every step end: rows 1.. of an every-step sink, then the final state.
Peaks peaks_from_rows(const Airframe& a, const std::vector<Px4Sample>& rows, const Px4Metrics& m) {
  Peaks p;
  auto take = [&](const Eigen::Vector4d& q, const Eigen::Vector4d& rotor) {
    p.tilt = std::fmax(p.tilt, tilt_of(q));
    for (int i = 0; i < 4; ++i) p.current = std::fmax(p.current, current_of(a, rotor[i]));
  };
  for (std::size_t k = 1; k < rows.size(); ++k) take(rows[k].q, rows[k].rotor_speed);
  take(m.final_q, m.final_rotor_speed);
  return p;
}

TEST(Px4Peaks, AreTheLargestTiltAndCurrentOverTheStepEnds) {
  for (Task task : {Task::step, Task::helix}) {
    const Airframe a;
    RunOptions o;
    o.task = task;
    o.duration = 3.0;
    std::vector<Px4Sample> rows;
    const Px4Metrics m = simulate_px4(a, x500_settings(), o, [&](const Px4Sample& s) { rows.push_back(s); }, 1);
    ASSERT_EQ(static_cast<long>(rows.size()), 6000);
    const Peaks p = peaks_from_rows(a, rows, m);
    EXPECT_EQ(m.peak_tilt, p.tilt) << task_name(task);
    EXPECT_EQ(m.peak_current, p.current) << task_name(task);
    // A 1 m step tilts the x500 by tens of degrees at most; the motors carry more than the hover current.
    EXPECT_GT(m.peak_tilt, 0.01) << task_name(task);
    EXPECT_LT(m.peak_tilt, 1.0) << task_name(task);
    EXPECT_GT(m.peak_current, current_of(a, m.hover_rotor_speed)) << task_name(task);
  }
}

TEST(Px4Peaks, OfADivergedRunStopAtItsDivergence) {
  const Airframe a;
  CascadeSettings s = x500_settings();
  s.rate.p = s.rate.p * 0.01f;
  s.rate.i = s.rate.i * 0.01f;
  RunOptions o;
  o.task = Task::step;
  std::vector<Px4Sample> rows;
  const Px4Metrics m = simulate_px4(a, s, o, [&](const Px4Sample& r) { rows.push_back(r); }, 1);
  ASSERT_TRUE(m.diverged);
  const Peaks p = peaks_from_rows(a, rows, m);
  EXPECT_EQ(m.peak_tilt, p.tilt);
  EXPECT_EQ(m.peak_current, p.current);
}

}  // namespace
}  // namespace quadtune::px4
