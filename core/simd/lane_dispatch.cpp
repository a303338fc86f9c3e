// simulate_lanes() and the choice of its kernel (docs/model.md#simulations-in-lanes): the
// per-target kernels (core/simd/lane_kernel_*.cpp) are compiled for their instruction sets, and
// which of them the machine can run is Highway's runtime detection (hwy::SupportedTargets():
// CPUID and the operating system's saved register state, the part of dispatch that is easy to
// get subtly wrong by hand). Tests and benchmarks force a target through Highway's own switch
// (hwy::SetSupportedTargetsForTest) and then ask for Auto.
#include <atomic>
#include <stdexcept>

#include <hwy/targets.h>

#include "core/simd/lane_batch.hpp"
#include "core/simd/lane_targets.hpp"
#include "core/simd/px4_lane_targets.hpp"

namespace quadtune {

namespace {

using Kernel = void (*)(const SimSetup&, std::span<const LaneRun>, RunSummary*);

// The evaluators batch runs into lanes unless `--simd off`; the kernel is the best the machine
// has until set_lane_target() says otherwise.
bool g_lanes_enabled = true;
LaneTarget g_target = LaneTarget::Auto;
// Resolved on first use (after any targets forced through Highway), by whichever thread comes
// first: they all resolve the same kernel.
std::atomic<Kernel> g_kernel{nullptr};

/// Highway's target bit(s) for ours (any of them will do: AVX3_DL and the Zen 4 target
/// include AVX-512 as we use it).
std::int64_t hwy_bits(LaneTarget t) {
  switch (t) {
    case LaneTarget::Avx512: return HWY_AVX3 | HWY_AVX3_DL
#ifdef HWY_AVX3_ZEN4
                                    | HWY_AVX3_ZEN4
#endif
          ;
    case LaneTarget::Avx2: return HWY_AVX2;
    case LaneTarget::Sse4: return HWY_SSE4;
    default: return 0;
  }
}

bool in_build_here(LaneTarget t) {
  switch (t) {
    case LaneTarget::Avx512: return QUADTUNE_LANE_KERNEL_AVX512 != 0;
    case LaneTarget::Avx2: return QUADTUNE_LANE_KERNEL_AVX2 != 0;
    case LaneTarget::Sse4: return QUADTUNE_LANE_KERNEL_SSE4 != 0;
    default: return true;
  }
}

bool machine_has(LaneTarget t) {
  if (t == LaneTarget::Off || t == LaneTarget::Auto || t == LaneTarget::Baseline) return true;
  return (hwy::SupportedTargets() & hwy_bits(t)) != 0;
}

/// The concrete target Auto stands for now: the best the machine (as Highway reports it) has.
LaneTarget resolve(LaneTarget t) {
  if (t != LaneTarget::Auto) return t;
  for (LaneTarget c : {LaneTarget::Avx512, LaneTarget::Avx2, LaneTarget::Sse4})
    if (in_build_here(c) && machine_has(c)) return c;
  return LaneTarget::Baseline;
}

Kernel kernel_for(LaneTarget t) {
  switch (t) {
#if QUADTUNE_LANE_KERNEL_AVX512
    case LaneTarget::Avx512: return lane_kernels::simulate_avx512;
#endif
#if QUADTUNE_LANE_KERNEL_AVX2
    case LaneTarget::Avx2: return lane_kernels::simulate_avx2;
#endif
#if QUADTUNE_LANE_KERNEL_SSE4
    case LaneTarget::Sse4: return lane_kernels::simulate_sse4;
#endif
    default: return lane_kernels::simulate_baseline;
  }
}

Px4LaneKernel px4_kernel_for(LaneTarget t) {
  switch (t) {
#if QUADTUNE_LANE_KERNEL_AVX512
    case LaneTarget::Avx512: return lane_kernels::simulate_avx512_px4;
#endif
#if QUADTUNE_LANE_KERNEL_AVX2
    case LaneTarget::Avx2: return lane_kernels::simulate_avx2_px4;
#endif
#if QUADTUNE_LANE_KERNEL_SSE4
    case LaneTarget::Sse4: return lane_kernels::simulate_sse4_px4;
#endif
    default: return lane_kernels::simulate_baseline_px4;
  }
}

}  // namespace

Px4LaneKernel px4_lane_kernel() { return px4_kernel_for(resolve(g_target)); }

int px4_lane_width() {
  switch (resolve(g_target)) {
    case LaneTarget::Avx512: return 8;
    case LaneTarget::Avx2: return 4;
    default: return 2;
  }
}

std::optional<std::string> lanes_unsupported(const SimSetup& s) {
  // Every effect runs in the lanes (core/simulation_driver.hpp); only DP45's step control is
  // per run, and a batch of runs with different step sizes is not a lockstep.
  if (s.method == IntegratorMethod::DP45) return "the adaptive DP45 solver steps each run alone";
  return std::nullopt;
}

void simulate_lanes(const SimSetup& setup, std::span<const LaneRun> runs,
                    std::span<RunSummary> out) {
  if (runs.empty() || runs.size() > static_cast<std::size_t>(kLaneWidth) ||
      out.size() < runs.size())
    throw std::invalid_argument("simulate_lanes: 1 to 8 runs, and room for their summaries");
  Kernel k = g_kernel.load(std::memory_order_relaxed);
  if (!k) {
    k = kernel_for(resolve(g_target));
    g_kernel.store(k, std::memory_order_relaxed);
  }
  k(setup, runs, out.data());
}

bool lane_target_in_build(LaneTarget t) { return in_build_here(t); }

std::string_view lane_target_name(LaneTarget t) {
  switch (t) {
    case LaneTarget::Off: return "off";
    case LaneTarget::Auto: return "auto";
    case LaneTarget::Avx512: return "avx512";
    case LaneTarget::Avx2: return "avx2";
    case LaneTarget::Sse4: return "sse4";
    case LaneTarget::Baseline: return "baseline";
  }
  return "?";
}

std::optional<LaneTarget> parse_lane_target(std::string_view name) {
  for (LaneTarget t : {LaneTarget::Off, LaneTarget::Auto, LaneTarget::Avx512, LaneTarget::Avx2,
                       LaneTarget::Sse4, LaneTarget::Baseline})
    if (name == lane_target_name(t)) return t;
  return std::nullopt;
}

std::optional<std::string> lane_target_unavailable(LaneTarget t) {
  if (!in_build_here(t))
    return std::string(lane_target_name(t)) +
           " is not in this build (x86-64 only; a build configured with "
           "-DQUADTUNE_LANE_KERNELS=native has only the host's best kernel)";
  if (!machine_has(t))
    return "this machine has no " + std::string(lane_target_name(t)) +
           " (it has: " + lane_targets_available() + ")";
  return std::nullopt;
}

std::string lane_targets_available() {
  std::string names;
  for (LaneTarget t : {LaneTarget::Avx512, LaneTarget::Avx2, LaneTarget::Sse4,
                       LaneTarget::Baseline}) {
    if (!in_build_here(t) || !machine_has(t)) continue;
    if (!names.empty()) names += ", ";
    names += lane_target_name(t);
  }
  return names;
}

void set_lane_target(LaneTarget t) {
  if (auto why = lane_target_unavailable(t)) throw std::invalid_argument(*why);
  g_lanes_enabled = t != LaneTarget::Off;
  g_target = t == LaneTarget::Off ? LaneTarget::Auto : t;
  g_kernel.store(kernel_for(resolve(g_target)), std::memory_order_relaxed);
}

bool lanes_enabled() { return g_lanes_enabled; }

std::string lane_target_in_use() {
  return std::string(lane_target_name(resolve(g_target)));
}

}  // namespace quadtune
