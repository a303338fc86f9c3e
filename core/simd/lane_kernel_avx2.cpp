// The lane kernel for AVX2 (four doubles per register); CMakeLists.txt sets this file's instruction-set flags.
#define QUADTUNE_LANE_ISA isa_avx2
#define QUADTUNE_LANE_KERNEL simulate_avx2
#define QUADTUNE_LANE_WIDTH 4
#include "core/simd/lane_kernel.hpp"
#include "core/simd/px4_lane_kernel.hpp"
