#pragma once
// The lane kernels, one per instruction set (core/simd/lane_kernel.hpp, compiled by
// core/simd/lane_kernel_*.cpp with that set's compiler flags). simulate_lanes()
// (core/simd/lane_dispatch.cpp) calls the one set_lane_target() chose; only it includes this.
#include <span>

#include "core/simd/lane_batch.hpp"

namespace quadtune::lane_kernels {

// Same contract as simulate_lanes(), which has checked the batch's size.
void simulate_baseline(const SimSetup& setup, std::span<const LaneRun> runs, RunSummary* out);
// The x86-64 kernels the build has (CMakeLists.txt: QUADTUNE_LANE_KERNELS).
#if QUADTUNE_LANE_KERNEL_SSE4
void simulate_sse4(const SimSetup& setup, std::span<const LaneRun> runs, RunSummary* out);
#endif
#if QUADTUNE_LANE_KERNEL_AVX2
void simulate_avx2(const SimSetup& setup, std::span<const LaneRun> runs, RunSummary* out);
#endif
#if QUADTUNE_LANE_KERNEL_AVX512
void simulate_avx512(const SimSetup& setup, std::span<const LaneRun> runs, RunSummary* out);
#endif

}  // namespace quadtune::lane_kernels
