// The lane path's entry: gathers a batch into lanes and runs the driver
// (core/simd/lane_run.hpp) for its controller kind (docs/model.md#simulations-in-lanes).
// Compiled for the build's baseline instruction set; dispatch per SIMD target is the next step
// (docs/model.md says where it stands).
#include "core/simd/lane_batch.hpp"

#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "core/simd/lane_run.hpp"

namespace quadtune {

namespace {

using L = Lanes<kLaneWidth>;
constexpr int W = kLaneWidth;

/// Lane i of a struct of Lanes from the struct of doubles with the same members in the same
/// order (a Gains struct, QuadParams): member k of `one` lands in lane i of member k of `all`.
template <class Of, class One>
void set_lane(Of& all, const One& one, int i) {
  constexpr std::size_t n = sizeof(One) / sizeof(double);
  static_assert(sizeof(Of) == n * sizeof(L), "the lane struct must mirror the double struct");
  auto* dst = reinterpret_cast<unsigned char*>(&all);
  const auto* src = reinterpret_cast<const unsigned char*>(&one);
  for (std::size_t k = 0; k < n; ++k)
    std::memcpy(dst + k * sizeof(L) + static_cast<std::size_t>(i) * sizeof(double),
                src + k * sizeof(double), sizeof(double));
}

template <class One, class Lane>
void dispatch(const SimSetup& setup, std::span<const LaneRun> runs, const QuadParamsOf<L>& truth,
              const PlantSample* const* samples, RunSummary* out) {
  typename Lane::Gains gains;
  for (int i = 0; i < W; ++i) {
    const auto& c = std::get<One>(*runs[static_cast<std::size_t>(i) < runs.size() ? i : 0].controller);
    set_lane(gains, c.gains(), i);
  }
  const Lane controller(gains, std::get<One>(*runs[0].controller).context());
  lanes_detail::run_lanes(setup, controller, truth, samples, static_cast<int>(runs.size()), out);
}

}  // namespace

std::optional<std::string> lanes_unsupported(const SimSetup& s) {
  if (s.method == IntegratorMethod::DP45) return "the adaptive DP45 solver steps each run alone";
  if (s.terms.rotor_lag) return "the rotor lag is not in the lane path";
  if (s.terms.delay) return "the measurement delay is not in the lane path";
  if (s.terms.turbulence) return "turbulence is not in the lane path";
  return std::nullopt;
}

void simulate_lanes(const SimSetup& setup, std::span<const LaneRun> runs,
                    std::span<RunSummary> out) {
  if (runs.empty() || runs.size() > static_cast<std::size_t>(W) || out.size() < runs.size())
    throw std::invalid_argument("simulate_lanes: 1 to 8 runs, and room for their summaries");
  const PlantSample* samples[W];
  QuadParamsOf<L> truth;
  for (int i = 0; i < W; ++i) {
    samples[i] = runs[static_cast<std::size_t>(i) < runs.size() ? i : 0].sample;
    set_lane(truth, samples[i]->truth, i);
  }
  switch (kind_of(*runs[0].controller)) {
    case ControllerKind::PC:
      dispatch<PcController, PcControllerOf<L>>(setup, runs, truth, samples, out.data());
      break;
    case ControllerKind::WC:
      dispatch<WcController, WcControllerOf<L>>(setup, runs, truth, samples, out.data());
      break;
    case ControllerKind::MC:
      dispatch<McController, McControllerOf<L>>(setup, runs, truth, samples, out.data());
      break;
    case ControllerKind::SC:
      dispatch<ScController, ScControllerOf<L>>(setup, runs, truth, samples, out.data());
      break;
  }
}

namespace {

// Off by default while the lanes run at the baseline instruction set, where they are slower
// than the scalar path (bench/results/lanes.md).
bool g_lanes_enabled = false;

}  // namespace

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
  for (LaneTarget t : {LaneTarget::Off, LaneTarget::Auto, LaneTarget::Avx512, LaneTarget::Avx2, LaneTarget::Sse4,
                       LaneTarget::Baseline})
    if (name == lane_target_name(t)) return t;
  return std::nullopt;
}

std::optional<std::string> lane_target_unavailable(LaneTarget t) {
  if (t == LaneTarget::Off || t == LaneTarget::Auto || t == LaneTarget::Baseline)
    return std::nullopt;
  return std::string(lane_target_name(t)) +
         " is not in this build: the lanes run at the build's baseline instruction set";
}

void set_lane_target(LaneTarget t) {
  if (auto why = lane_target_unavailable(t)) throw std::invalid_argument(*why);
  g_lanes_enabled = t != LaneTarget::Off;
}

bool lanes_enabled() { return g_lanes_enabled; }

std::string lane_target_in_use() { return "baseline"; }

}  // namespace quadtune
