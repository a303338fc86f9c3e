#include "trajgen/task.hpp"

#include <sys/wait.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/enums.hpp"

// Heap allocations are counted (counting_allocator.hpp) to show the hot paths make none.
#include "counting_allocator.hpp"

namespace quadtune {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kW = kHelixK2 * kPi;
constexpr double kHelixEnd = 8.0 * kPi;

TaskReference make(TaskKind kind, TrajMode traj, YawMode yaw = YawMode::Shaped,
                   bool join = false) {
  TaskOptions o;
  o.kind = kind;
  o.traj = traj;
  o.yaw = yaw;
  o.velocity_continuous_join = join;
  return TaskReference(o);
}

struct Point { double x, y, z, psi; };
const Point kP2P[5] = {{1, 1, 1, kPi / 10}, {0, 1, 1, kPi / 10}, {0, 0, 1, -kPi / 10},
                       {1, 0, 1, -kPi / 10}, {1, 0, 0, 0}};

void expect_at(const Reference& r, const Point& p, double tol, const std::string& where) {
  EXPECT_NEAR(r.pos.x(), p.x, tol) << where;
  EXPECT_NEAR(r.pos.y(), p.y, tol) << where;
  EXPECT_NEAR(r.pos.z(), p.z, tol) << where;
  EXPECT_NEAR(r.psi, p.psi, tol) << where;
}

void expect_at_rest(const Reference& r, double tol, const std::string& where) {
  EXPECT_NEAR(r.vel.norm(), 0.0, tol) << where;
  EXPECT_NEAR(r.acc.norm(), 0.0, tol) << where;
  EXPECT_NEAR(r.psi_dot, 0.0, tol) << where;
  EXPECT_NEAR(r.psi_ddot, 0.0, tol) << where;
}

// --- names and options -----------------------------------------------------------------

TEST(TaskOptions, DefaultsAreValid) {
  const TaskOptions o;
  EXPECT_EQ(o.validate(), std::nullopt);
  EXPECT_EQ(o.kind, TaskKind::P2P);
  EXPECT_EQ(o.traj, TrajMode::T);
  EXPECT_EQ(o.yaw, YawMode::Shaped);
  EXPECT_FALSE(o.velocity_continuous_join);
}

TEST(TaskOptions, ValidateRejectsValuesOutsideTheEnums) {
  TaskOptions o;
  o.kind = static_cast<TaskKind>(7);
  EXPECT_EQ(o.validate().value_or(""), "task.kind = 7: must be p2p or helix");
  o = TaskOptions{};
  o.traj = static_cast<TrajMode>(5);
  EXPECT_EQ(o.validate().value_or(""), "task.traj = 5: must be NT or T");
  o = TaskOptions{};
  o.yaw = static_cast<YawMode>(-1);
  EXPECT_EQ(o.validate().value_or(""), "task.yaw = -1: must be shaped or steps");
  EXPECT_THROW(TaskReference{o}, std::invalid_argument);
}

TEST(TaskNames, ParseAndNameRoundTrip) {
  for (TaskKind k : {TaskKind::P2P, TaskKind::Helix})
    EXPECT_EQ(task_kind_table().parse(task_kind_name(k)), k);
  for (TrajMode m : {TrajMode::NT, TrajMode::T})
    EXPECT_EQ(traj_mode_table().parse(traj_mode_name(m)), m);
  for (YawMode y : {YawMode::Shaped, YawMode::Steps})
    EXPECT_EQ(yaw_mode_table().parse(yaw_mode_name(y)), y);
  EXPECT_EQ(task_kind_name(TaskKind::P2P), "p2p");
  EXPECT_EQ(traj_mode_name(TrajMode::NT), "NT");
  EXPECT_EQ(yaw_mode_name(YawMode::Steps), "steps");
}

TEST(TaskNames, ParsingIgnoresCaseAndRejectsUnknownNames) {
  EXPECT_EQ(traj_mode_table().parse("nt"), TrajMode::NT);
  EXPECT_EQ(traj_mode_table().parse("t"), TrajMode::T);
  EXPECT_EQ(task_kind_table().parse("Helix"), TaskKind::Helix);
  EXPECT_EQ(yaw_mode_table().parse("STEPS"), YawMode::Steps);
  EXPECT_EQ(task_kind_table().parse("foo"), std::nullopt);
  EXPECT_EQ(traj_mode_table().parse("TT"), std::nullopt);
  EXPECT_EQ(yaw_mode_table().parse(""), std::nullopt);
}

TEST(TaskReference, DurationIsTheTasksTs) {
  EXPECT_EQ(make(TaskKind::P2P, TrajMode::T).duration(), 25.0);
  EXPECT_EQ(make(TaskKind::P2P, TrajMode::NT).duration(), 25.0);
  EXPECT_EQ(make(TaskKind::Helix, TrajMode::T).duration(), 30.0);
  EXPECT_EQ(make(TaskKind::Helix, TrajMode::NT).duration(), 30.0);
}

// --- p2p -------------------------------------------------------------------------------

TEST(P2PTask, TStartsAtTheStartStateAndMeetsEachSetPointAtItsSegmentEnd) {
  const TaskReference ref = make(TaskKind::P2P, TrajMode::T);
  expect_at(ref.at(0.0), {0, 0, 0, 0}, 1e-15, "t = 0");
  expect_at_rest(ref.at(0.0), 1e-15, "t = 0");
  for (int k = 0; k < 5; ++k) {
    const double t = 5.0 * (k + 1);
    const std::string where = "t = " + std::to_string(t);
    expect_at(ref.at(t), kP2P[k], 1e-12, where);
    expect_at_rest(ref.at(t), 1e-12, where);
  }
  // Halfway through segment 2 every axis is halfway between set points 1 and 2.
  expect_at(ref.at(7.5), {0.5, 1, 1, kPi / 10}, 1e-12, "t = 7.5");
}

TEST(P2PTask, TIsTheMinimumJerkQuinticOfEachSegment) {
  const TaskReference ref = make(TaskKind::P2P, TrajMode::T);
  const QuinticSegment first = QuinticSegment::rest_to_rest(5.0, 0.0, 1.0);
  for (double t = 0.0; t <= 5.0; t += 0.5) {
    EXPECT_NEAR(ref.at(t).pos.x(), first.eval(t).q, 1e-14) << t;
    EXPECT_NEAR(ref.at(t).psi, kPi / 10 * first.eval(t).q, 1e-14) << t;
  }
}

TEST(P2PTask, NTSegmentsAreClosedOnTheRight) {
  const TaskReference ref = make(TaskKind::P2P, TrajMode::NT);
  expect_at(ref.at(0.0), kP2P[0], 0.0, "t = 0");
  for (int k = 0; k < 4; ++k) {
    const double tb = 5.0 * (k + 1);
    expect_at(ref.at(tb), kP2P[k], 0.0, "t = boundary " + std::to_string(tb));
    expect_at(ref.at(tb + 1e-9), kP2P[k + 1], 0.0, "just after " + std::to_string(tb));
    expect_at_rest(ref.at(tb), 0.0, "boundary");
  }
  expect_at(ref.at(25.0), kP2P[4], 0.0, "t = 25");
}

TEST(P2PTask, YawStepsKeepTheTasksYawWhilePositionsAreShaped) {
  const TaskReference steps = make(TaskKind::P2P, TrajMode::T, YawMode::Steps);
  const TaskReference shaped = make(TaskKind::P2P, TrajMode::T, YawMode::Shaped);
  const TaskReference nt = make(TaskKind::P2P, TrajMode::NT);
  for (double t = 0.0; t <= 25.0; t += 0.25) {
    EXPECT_EQ(steps.at(t).psi, nt.at(t).psi) << t;
    EXPECT_EQ(steps.at(t).psi_dot, 0.0) << t;
    EXPECT_EQ(steps.at(t).pos, shaped.at(t).pos) << t;
  }
  EXPECT_EQ(steps.at(0.0).psi, kPi / 10);  // value at t = 0 belongs to the first segment
  EXPECT_EQ(shaped.at(0.0).psi, 0.0);
  EXPECT_GT(shaped.at(2.5).psi_dot, 0.0);
}

TEST(P2PTask, NTYawModeHasNoEffect) {
  const TaskReference a = make(TaskKind::P2P, TrajMode::NT, YawMode::Shaped);
  const TaskReference b = make(TaskKind::P2P, TrajMode::NT, YawMode::Steps);
  for (double t = 0.0; t <= 25.0; t += 0.5) EXPECT_EQ(a.at(t).psi, b.at(t).psi) << t;
}

// --- helix -----------------------------------------------------------------------------

Point helix_point(double t) {
  return {kHelixK1 * std::cos(kW * t), kHelixK1 * std::sin(kW * t), t / kHelixK3, kPi / 10};
}

TEST(HelixTask, NTValuesAtZeroAndAtTheHelixEnd) {
  const TaskReference ref = make(TaskKind::Helix, TrajMode::NT);
  const Reference r0 = ref.at(0.0);
  expect_at(r0, {0.4, 0, 0, kPi / 10}, 1e-15, "t = 0");
  EXPECT_NEAR((r0.vel - Eigen::Vector3d(0, kHelixK1 * kW, 1 / kHelixK3)).norm(), 0, 1e-15);
  EXPECT_NEAR((r0.acc - Eigen::Vector3d(-kHelixK1 * kW * kW, 0, 0)).norm(), 0, 1e-15);
  // t = 8 pi still on the helix; just after, the hover point.
  expect_at(ref.at(kHelixEnd), helix_point(kHelixEnd), 1e-14, "t = 8 pi");
  expect_at(ref.at(kHelixEnd + 1e-9), {0, 0, kHelixEnd / kHelixK3, kPi / 10}, 0.0,
            "t = 8 pi + 1e-9");
  expect_at_rest(ref.at(kHelixEnd + 1e-9), 0.0, "hover");
  expect_at(ref.at(27.0), {0, 0, kHelixEnd / kHelixK3, kPi / 10}, 0.0, "t = 27");
  expect_at(ref.at(27.0 + 1e-9), {0, 0, 0, -kPi / 10}, 0.0, "t = 27 + 1e-9");
  expect_at(ref.at(30.0), {0, 0, 0, -kPi / 10}, 0.0, "t = 30");
}

TEST(HelixTask, TValuesAtZeroAndAtTheHelixEnd) {
  const TaskReference ref = make(TaskKind::Helix, TrajMode::T);
  expect_at(ref.at(0.0), {0.4, 0, 0, 0}, 1e-15, "t = 0");  // yaw shaped from psi = 0
  expect_at(ref.at(kHelixEnd), helix_point(kHelixEnd), 1e-12, "t = 8 pi");
  // No jump: just after 8 pi the quintic starts from the helix end, at rest.
  expect_at(ref.at(kHelixEnd + 1e-9), helix_point(kHelixEnd), 1e-9, "t = 8 pi + 1e-9");
  EXPECT_NEAR(ref.at(kHelixEnd + 1e-9).vel.norm(), 0.0, 1e-6);
  expect_at(ref.at(27.0), {0, 0, kHelixEnd / kHelixK3, kPi / 10}, 1e-12, "t = 27");
  expect_at_rest(ref.at(27.0), 1e-12, "t = 27");
  expect_at(ref.at(30.0), {0, 0, 0, -kPi / 10}, 1e-12, "t = 30");
  expect_at_rest(ref.at(30.0), 1e-12, "t = 30");
}

TEST(HelixTask, YawStepsJumpAtZeroAndAfter27) {
  const TaskReference steps = make(TaskKind::Helix, TrajMode::T, YawMode::Steps);
  const TaskReference shaped = make(TaskKind::Helix, TrajMode::T, YawMode::Shaped);
  EXPECT_EQ(steps.at(0.0).psi, kPi / 10);
  EXPECT_EQ(steps.at(27.0).psi, kPi / 10);
  EXPECT_EQ(steps.at(27.0 + 1e-9).psi, -kPi / 10);
  EXPECT_EQ(steps.at(12.0).psi_dot, 0.0);
  EXPECT_EQ(shaped.at(0.0).psi, 0.0);
  EXPECT_NEAR(shaped.at(kHelixEnd).psi, kPi / 10, 1e-12);
  EXPECT_NEAR(shaped.at(4.0 * kPi).psi, kPi / 20, 1e-12);  // quintic midpoint
  EXPECT_NEAR(shaped.at(28.5).psi, 0.0, 1e-12);
  EXPECT_NEAR(shaped.at(30.0).psi, -kPi / 10, 1e-12);
  for (double t = 0.0; t <= 30.0; t += 0.5) EXPECT_EQ(steps.at(t).pos, shaped.at(t).pos) << t;
}

TEST(HelixTask, AnalyticDerivativesMatchFiniteDifferences) {
  for (TrajMode m : {TrajMode::NT, TrajMode::T}) {
    const TaskReference ref = make(TaskKind::Helix, m);
    const double h = 1e-5;
    for (double t = 0.3; t < kHelixEnd - 0.1; t += 0.7) {
      const Reference a = ref.at(t - h), c = ref.at(t), b = ref.at(t + h);
      EXPECT_NEAR((c.vel - (b.pos - a.pos) / (2 * h)).norm(), 0.0, 1e-8) << t;
      EXPECT_NEAR((c.acc - (b.vel - a.vel) / (2 * h)).norm(), 0.0, 1e-8) << t;
      EXPECT_NEAR((c.jerk - (b.acc - a.acc) / (2 * h)).norm(), 0.0, 1e-8) << t;
      EXPECT_NEAR(c.psi_dot, (b.psi - a.psi) / (2 * h), 1e-8) << t;
    }
  }
}

TEST(HelixTask, VelocityContinuousJoinLeavesTheHelixWithItsOwnRates) {
  const TaskReference join = make(TaskKind::Helix, TrajMode::T, YawMode::Shaped, true);
  const TaskReference rest = make(TaskKind::Helix, TrajMode::T, YawMode::Shaped, false);
  const Reference on = join.at(kHelixEnd);
  const Reference after = join.at(kHelixEnd + 1e-9);
  EXPECT_NEAR((after.pos - on.pos).norm(), 0.0, 1e-8);
  EXPECT_NEAR((after.vel - on.vel).norm(), 0.0, 1e-8);
  EXPECT_NEAR((after.acc - on.acc).norm(), 0.0, 1e-6);
  EXPECT_GT(on.vel.norm(), 0.3);
  EXPECT_NEAR(rest.at(kHelixEnd + 1e-9).vel.norm(), 0.0, 1e-6);
  // Both still reach the hover point at rest at t = 27.
  expect_at(join.at(27.0), {0, 0, kHelixEnd / kHelixK3, kPi / 10}, 1e-12, "t = 27");
  expect_at_rest(join.at(27.0), 1e-12, "t = 27");
}

// --- every task ------------------------------------------------------------------------

TEST(TaskReference, DerivativesMatchFiniteDifferencesInsideSegments) {
  const double h = 1e-5;
  for (TaskKind k : {TaskKind::P2P, TaskKind::Helix})
    for (TrajMode m : {TrajMode::NT, TrajMode::T})
      for (YawMode y : {YawMode::Shaped, YawMode::Steps}) {
        const TaskReference ref = make(k, m, y);
        for (int i = 0; 0.13 + 0.29 * i + h < ref.duration(); ++i) {
          const double t = 0.13 + 0.29 * i;
          const Reference a = ref.at(t - h), c = ref.at(t), b = ref.at(t + h);
          if (ref.pieces().segment_index(t - h) != ref.pieces().segment_index(t + h)) continue;
          EXPECT_NEAR((c.vel - (b.pos - a.pos) / (2 * h)).norm(), 0.0, 1e-7) << t;
          EXPECT_NEAR((c.acc - (b.vel - a.vel) / (2 * h)).norm(), 0.0, 1e-7) << t;
          EXPECT_NEAR(c.psi_dot, (b.psi - a.psi) / (2 * h), 1e-7) << t;
          EXPECT_NEAR(c.psi_ddot, (b.psi_dot - a.psi_dot) / (2 * h), 1e-7) << t;
        }
      }
}

TEST(TaskReference, AtDoesNotAllocate) {
  const TaskReference ref = make(TaskKind::Helix, TrajMode::T);
  double sink = 0.0;
  const long before = g_allocations.load();
  for (int k = 0; k <= 30000; ++k) sink += ref.at(k * 1e-3).pos.x();
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(TaskReference, FromPlanRunsToTheLastWaypoint) {
  PlanSpec s;
  s.waypoints.resize(2);
  s.waypoints[0].t = 0.0;
  s.waypoints[1].t = 4.0;
  s.waypoints[1].pos << 1.0, 2.0, 3.0, 0.5;
  const TaskReference ref{Plan(s)};
  EXPECT_EQ(ref.duration(), 4.0);
  EXPECT_EQ(ref.options(), std::nullopt);
  EXPECT_NEAR(ref.at(4.0).pos.z(), 3.0, 1e-12);
  EXPECT_NEAR(ref.at(2.0).pos.y(), 1.0, 1e-12);
}

// --- the `reference` command -----------------------------------------------------------

struct CliRun {
  int exit_code;
  std::string output;
};

CliRun run_cli(const std::string& args) {
  const std::string cmd = std::string(QUADTUNE_BINARY) + " " + args;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("popen failed: " + cmd);
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) out.push_back(l);
  return out;
}

TEST(ReferenceCommand, PrintsHeaderAndOneRowPerSample) {
  const CliRun r = run_cli("reference --task p2p --traj T --dt 0.5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto ls = lines(r.output);
  ASSERT_EQ(ls.size(), 1u + 51u);  // t = 0, 0.5, ..., 25
  EXPECT_EQ(ls[0], "t,x,y,z,psi,vx,vy,vz,psi_dot,ax,ay,az,psi_ddot,jx,jy,jz,psi_dddot");
  EXPECT_EQ(ls[1].rfind("0,0,0,0,0,", 0), 0u) << ls[1];
  EXPECT_EQ(ls.back().rfind("25,1,0,0,0,", 0), 0u) << ls.back();
  std::size_t commas = 0;
  for (char c : ls[10]) commas += c == ',';
  EXPECT_EQ(commas, 16u);
}

TEST(ReferenceCommand, UnknownTaskExitsWithUsageError) {
  const CliRun r = run_cli("reference --task foo --traj T 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--task = foo: expected p2p or helix"), std::string::npos) << r.output;
}

TEST(ReferenceCommand, FlagNamesFollowTheEnumTables) {
  // One case rule for every name (core/enum_table.hpp), and the table's expected text.
  const CliRun same = run_cli("reference --task P2P --traj t --yaw Steps --dt 5");
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_EQ(same.output, run_cli("reference --task p2p --traj T --yaw steps --dt 5").output);
  const CliRun r = run_cli("reference --task p2p --traj T --yaw spin 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--yaw = spin: expected shaped or steps"), std::string::npos) << r.output;
}

TEST(ReferenceCommand, NonPositiveStepExitsWithUsageError) {
  const CliRun r = run_cli("reference --task helix --traj NT --dt 0 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--dt = 0: must be finite and > 0"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace quadtune
