#include "trajgen/quintic_block.hpp"

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "trajgen/piecewise_reference.hpp"
#include "trajgen/task.hpp"

namespace quadtune {
namespace {

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

AxisState random_state(Rng& rng) {
  return {uniform(rng, -5.0, 5.0), uniform(rng, -3.0, 3.0), uniform(rng, -2.0, 2.0)};
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Times that probe both halves, the half-way switch, the ends and just inside them.
std::vector<double> probe_times(double T, Rng& rng) {
  std::vector<double> t = {0.0, T, 0.5 * T, std::nextafter(0.5 * T, 0.0),
                           std::nextafter(0.5 * T, T), std::nextafter(T, 0.0), 1e-300};
  for (int i = 0; i < 200; ++i) t.push_back(uniform(rng, 0.0, T));
  return t;
}

TEST(QuinticBlock, EqualsEachSegmentsEvalBitForBit) {
  Rng rng(derive_seed(20190845, {77}));
  for (int trial = 0; trial < 100; ++trial) {
    const double T = trial == 0 ? 25.0 : uniform(rng, 0.05, 12.0);
    std::array<QuinticSegment, 4> q;
    for (auto& s : q) s = QuinticSegment(T, random_state(rng), random_state(rng));
    const auto block = QuinticBlock::from({&q[0], &q[1], &q[2], &q[3]});
    ASSERT_TRUE(block.has_value());
    for (const double t : probe_times(T, rng)) {
      AxisSamples4 b;
      ASSERT_TRUE(block->eval(t, b)) << "t = " << t;
      for (std::size_t i = 0; i < 4; ++i) {
        const AxisSample want = q[i].eval(t);
        EXPECT_EQ(bits(b.q[i]), bits(want.q)) << "trial " << trial << " axis " << i << " t " << t;
        EXPECT_EQ(bits(b.v[i]), bits(want.v)) << "trial " << trial << " axis " << i << " t " << t;
        EXPECT_EQ(bits(b.a[i]), bits(want.a)) << "trial " << trial << " axis " << i << " t " << t;
        EXPECT_EQ(bits(b.j[i]), bits(want.j)) << "trial " << trial << " axis " << i << " t " << t;
      }
    }
  }
}

TEST(QuinticBlock, DeclinesTimesOutsideTheSegmentWhereSegmentsClamp) {
  const QuinticSegment q = QuinticSegment::rest_to_rest(2.0, 0.0, 1.0);
  const auto block = QuinticBlock::from({&q, &q, &q, &q});
  ASSERT_TRUE(block.has_value());
  AxisSamples4 b;
  EXPECT_FALSE(block->eval(-1e-12, b));
  EXPECT_FALSE(block->eval(std::nextafter(2.0, 3.0), b));
  EXPECT_FALSE(block->eval(std::nan(""), b));
}

TEST(QuinticBlock, NeedsOneDurationForAllFourAxes) {
  const QuinticSegment a = QuinticSegment::rest_to_rest(2.0, 0.0, 1.0);
  const QuinticSegment b = QuinticSegment::rest_to_rest(std::nextafter(2.0, 3.0), 0.0, 1.0);
  EXPECT_FALSE(QuinticBlock::from({&a, &a, &b, &a}).has_value());
  EXPECT_TRUE(QuinticBlock::from({&a, &a, &a, &a}).has_value());
}

// The fast path of PiecewiseReference::at against the axis-by-axis evaluation it replaces,
// on the paper's p2p task in T form (all quintics) across its whole span and beyond.
TEST(QuinticBlock, PiecewiseReferenceAtEqualsAxisByAxisEvaluation) {
  TaskOptions o;
  o.kind = TaskKind::P2P;
  o.traj = TrajMode::T;
  const TaskReference task(o);
  const PiecewiseReference& ref = task.pieces();
  for (double t = -0.5; t <= task.duration() + 0.5; t += 0.00025 * 7) {
    const Reference r = ref.at(t);
    const double tc = std::clamp(t, ref.start_time(), ref.end_time());
    const ReferenceSegment& seg = ref.segments()[ref.segment_index(tc)];
    const double local = tc - seg.t_start;
    const bool hold = tc != t;
    const AxisSample x = seg.axes[0].eval(local), y = seg.axes[1].eval(local),
                     z = seg.axes[2].eval(local), psi = seg.axes[3].eval(local);
    ASSERT_EQ(bits(r.pos.x()), bits(x.q)) << t;
    ASSERT_EQ(bits(r.pos.y()), bits(y.q)) << t;
    ASSERT_EQ(bits(r.pos.z()), bits(z.q)) << t;
    ASSERT_EQ(bits(r.psi), bits(psi.q)) << t;
    ASSERT_EQ(bits(r.vel.x()), bits(hold ? 0.0 : x.v)) << t;
    ASSERT_EQ(bits(r.acc.y()), bits(hold ? 0.0 : y.a)) << t;
    ASSERT_EQ(bits(r.jerk.z()), bits(hold ? 0.0 : z.j)) << t;
    ASSERT_EQ(bits(r.psi_ddot), bits(hold ? 0.0 : psi.a)) << t;
  }
}

}  // namespace
}  // namespace quadtune
