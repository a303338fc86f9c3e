#pragma once
// The px4 lane kernels, one per instruction set (core/simd/px4_lane_kernel.hpp, compiled by
// core/simd/lane_kernel_*.cpp beside the paper model's), and the one simulate_px4_lanes()
// calls: the kernel of the target set_lane_target() chose (core/simd/lane_dispatch.cpp).
namespace quadtune {

namespace px4 {
struct Px4Schedule;
struct Px4LanePlan;
struct Px4Raw;
}  // namespace px4

namespace lane_kernels {
// Runs plans[0..n) (1 <= n <= 8) into out[0..n), in parts of the target's width.
void simulate_baseline_px4(const px4::Px4Schedule& schedule, const px4::Px4LanePlan* const* plans, int n,
                           px4::Px4Raw* out);
void simulate_sse4_px4(const px4::Px4Schedule& schedule, const px4::Px4LanePlan* const* plans, int n,
                       px4::Px4Raw* out);
void simulate_avx2_px4(const px4::Px4Schedule& schedule, const px4::Px4LanePlan* const* plans, int n,
                       px4::Px4Raw* out);
void simulate_avx512_px4(const px4::Px4Schedule& schedule, const px4::Px4LanePlan* const* plans, int n,
                         px4::Px4Raw* out);
}  // namespace lane_kernels

using Px4LaneKernel = void (*)(const px4::Px4Schedule&, const px4::Px4LanePlan* const*, int, px4::Px4Raw*);
/// The px4 kernel of the target simulate_lanes() uses now (lane_target_in_use()).
Px4LaneKernel px4_lane_kernel();
/// Its lane width: 8 for AVX-512, 4 for AVX2, 2 for SSE4 and the baseline.
int px4_lane_width();

}  // namespace quadtune
