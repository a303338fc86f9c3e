// The lane kernel for AVX-512 (eight doubles per register: one lane batch); CMakeLists.txt sets this file's instruction-set flags.
#define QUADTUNE_LANE_ISA isa_avx512
#define QUADTUNE_LANE_KERNEL simulate_avx512
#define QUADTUNE_LANE_WIDTH 8
#include "core/simd/lane_kernel.hpp"
#include "core/simd/px4_lane_kernel.hpp"
