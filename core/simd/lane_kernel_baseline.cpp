// The lane kernel for the build's baseline instruction set (SSE2 on x86-64: two doubles per
// register), for machines without SSE4; CMakeLists.txt sets this file's instruction-set flags.
#define QUADTUNE_LANE_ISA isa_baseline
#define QUADTUNE_LANE_KERNEL simulate_baseline
#define QUADTUNE_LANE_WIDTH 2
#include "core/simd/lane_kernel.hpp"
#include "core/simd/px4_lane_kernel.hpp"
