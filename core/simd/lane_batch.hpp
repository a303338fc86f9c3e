#pragma once
// Many simulations per core (docs/model.md#simulations-in-lanes): up to kLaneWidth runs of one
// setup in the SIMD lanes of one thread, each run's RunSummary equal bit for bit to what
// simulate() returns for it, on every instruction set the kernels are built for.
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/controllers/any_controller.hpp"
#include "core/plant_sample.hpp"
#include "core/sim_setup.hpp"
#include "core/simulation.hpp"

namespace quadtune {

/// Runs per batch: one AVX-512 register of doubles (two AVX2, four SSE4 registers).
inline constexpr int kLaneWidth = 8;

/// One run of a lane batch.
struct LaneRun {
  const AnyController* controller = nullptr;
  const PlantSample* sample = nullptr;
  SampleSink* sink = nullptr;  ///< optional: receives the run's samples, as simulate()'s sink
};

/// Why a setup cannot run in lanes (the scalar path runs it), or nullopt when it can: lanes
/// integrate with BS3 or RK4, with every effect; DP45 steps each run alone.
[[nodiscard]] std::optional<std::string> lanes_unsupported(const SimSetup& setup);

/// Runs runs[i] into out[i]: 1 <= runs.size() <= kLaneWidth, every controller of one kind and
/// one context (the setup's), every sample valid for the setup (SimSetup::validate_sample),
/// and lanes_unsupported(setup) empty. Nothing is validated here, as in simulate().
void simulate_lanes(const SimSetup& setup, std::span<const LaneRun> runs,
                    std::span<RunSummary> out);

/// The instruction sets the lane path can use; Auto is the best the machine has, Off keeps
/// every run on the scalar path (`--simd off`, for comparison).
enum class LaneTarget { Off, Auto, Avx512, Avx2, Sse4, Baseline };

std::string_view lane_target_name(LaneTarget t);
std::optional<LaneTarget> parse_lane_target(std::string_view name);
/// Whether this build compiled the kernel for `t` (all do unless configured with
/// -DQUADTUNE_LANE_KERNELS=native); Off, Auto and Baseline always.
[[nodiscard]] bool lane_target_in_build(LaneTarget t);
/// Empty when this build and this machine have `t`; otherwise what is missing.
[[nodiscard]] std::optional<std::string> lane_target_unavailable(LaneTarget t);
/// The targets this machine can run, best first ("avx512, avx2, sse4, baseline").
std::string lane_targets_available();
/// From now on simulate_lanes() uses `t` (Auto: the best the machine has, as Highway detects
/// it), and the evaluators use the lanes unless `t` is Off. Call before any batch runs (not
/// thread-safe); throws std::invalid_argument when the build or the machine lacks `t`.
void set_lane_target(LaneTarget t);
/// Whether the evaluators batch runs into lanes: yes, unless set_lane_target(Off).
[[nodiscard]] bool lanes_enabled();
/// The target simulate_lanes() dispatches to now ("avx512", "avx2", "sse4" or "baseline").
std::string lane_target_in_use();

}  // namespace quadtune
