#pragma once
// One px4 lane kernel: the px4 closed loop (core/px4/px4_loop.hpp) with the cascade in
// Lanes<W, float> and the plant in Lanes<W, double>, W the doubles of one register of the
// target. Included by each per-target file (core/simd/lane_kernel_*.cpp) after
// core/simd/lane_kernel.hpp, with its QUADTUNE_LANE_ISA, QUADTUNE_LANE_KERNEL and
// QUADTUNE_LANE_WIDTH. The loop's templates are instantiated only with this target's lane
// types, so every symbol they emit is the target's own (scripts/check-lane-symbols).
#if !defined(QUADTUNE_LANE_ISA) || !defined(QUADTUNE_LANE_KERNEL) || !defined(QUADTUNE_LANE_WIDTH)
#error "define QUADTUNE_LANE_ISA, QUADTUNE_LANE_KERNEL and QUADTUNE_LANE_WIDTH before including px4_lane_kernel.hpp"
#endif

#include "core/px4/px4_loop.hpp"
#include "core/simd/px4_lane_targets.hpp"

#define QUADTUNE_PX4_KERNEL_NAME_(k) k##_px4
#define QUADTUNE_PX4_KERNEL_NAME(k) QUADTUNE_PX4_KERNEL_NAME_(k)

namespace quadtune {

void lane_kernels::QUADTUNE_PX4_KERNEL_NAME(QUADTUNE_LANE_KERNEL)(const px4::Px4Schedule& schedule,
                                                                  const px4::Px4LanePlan* const* plans, int n,
                                                                  px4::Px4Raw* out) {
  constexpr int kW = QUADTUNE_LANE_WIDTH;
  for (int first = 0; first < n; first += kW)
    px4::loop::run<Lanes<kW, float>, Lanes<kW, double>>(schedule, plans + first, n - first < kW ? n - first : kW,
                                                       out + first);
}

}  // namespace quadtune
