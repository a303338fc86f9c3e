// The lane kernel for SSE4.2 (two doubles per register); CMakeLists.txt sets this file's instruction-set flags.
#define QUADTUNE_LANE_ISA isa_sse4
#define QUADTUNE_LANE_KERNEL simulate_sse4
#define QUADTUNE_LANE_WIDTH 2
#include "core/simd/lane_kernel.hpp"
#include "core/simd/px4_lane_kernel.hpp"
