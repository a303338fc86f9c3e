#pragma once
// One lane kernel: gathers a batch into lanes and runs the driver (core/simulation_driver.hpp)
// for its controller kind (docs/model.md#simulations-in-lanes). Included once by each per-target
// file (core/simd/lane_kernel_*.cpp), which names the instruction set (QUADTUNE_LANE_ISA, the
// lane types' namespace) and the kernel (QUADTUNE_LANE_KERNEL) before including it, and which
// the build compiles for that instruction set. Nothing here may be an inline function outside
// the lane types' namespace that the compiler could emit out of line: scripts/check-lane-symbols
// (a test) fails the build's tests when one appears.
#if !defined(QUADTUNE_LANE_ISA) || !defined(QUADTUNE_LANE_KERNEL) || !defined(QUADTUNE_LANE_WIDTH)
#error "define QUADTUNE_LANE_ISA, QUADTUNE_LANE_KERNEL and QUADTUNE_LANE_WIDTH before including lane_kernel.hpp"
#endif

#include <algorithm>
#include <cstring>
#include <variant>

#include "core/simulation_driver.hpp"
#include "core/simd/lane_targets.hpp"

// The structs this kernel shares with the rest of the program (SimSetup, Sample, RunSummary)
// must have one layout in every file, whatever its instruction set (CMakeLists.txt).
static_assert(alignof(Eigen::Vector4d) == 16 && alignof(Eigen::Matrix2d) == 16,
              "Eigen's alignment must not follow the instruction set");

namespace quadtune {
inline namespace QUADTUNE_LANE_ISA {
namespace {

// The lanes of one register of this target: a batch of kLaneWidth runs goes through in
// kLaneWidth / W parts, so that each lane value fits one register (an AVX2 build holding eight
// doubles in two registers per value would run out of registers and spill).
constexpr int W = QUADTUNE_LANE_WIDTH;
using L = Lanes<W>;
static_assert(kLaneWidth % W == 0);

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

// std::get_if, not std::get: the kind was checked by the caller, and std::get's throwing path
// would be an out-of-line function shared with the other targets.
template <class One>
const One& controller_of(const LaneRun& run) {
  return *std::get_if<One>(run.controller);
}

template <class One, class Lane>
void run_kind(const SimSetup& setup, std::span<const LaneRun> runs, const QuadParamsOf<L>& truth,
              const PlantSample* const* samples, SampleSink* const* sinks, RunSummary* out) {
  typename Lane::Gains gains;
  for (int i = 0; i < W; ++i)
    set_lane(gains, controller_of<One>(runs[static_cast<std::size_t>(i) < runs.size() ? i : 0]).gains(),
             i);
  const Lane controller(gains, controller_of<One>(runs[0]).context());
  // The rotor lag changes the state's size: one instantiation each.
  const int n = static_cast<int>(runs.size());
  if (setup.terms.rotor_lag)
    driver::drive<Lane, true>(setup, controller, truth, samples, sinks, n, out);
  else
    driver::drive<Lane, false>(setup, controller, truth, samples, sinks, n, out);
}

}  // namespace
}  // namespace QUADTUNE_LANE_ISA

namespace {

void run_part(const SimSetup& setup, std::span<const LaneRun> runs, RunSummary* out) {
  const PlantSample* samples[W];
  SampleSink* sinks[W];
  QuadParamsOf<L> truth;
  for (int i = 0; i < W; ++i) {
    const bool real = static_cast<std::size_t>(i) < runs.size();
    samples[i] = runs[real ? i : 0].sample;
    sinks[i] = real ? runs[i].sink : nullptr;
    set_lane(truth, samples[i]->truth, i);
  }
  switch (kind_of(*runs[0].controller)) {
    case ControllerKind::PC:
      run_kind<PcController, PcControllerOf<L>>(setup, runs, truth, samples, sinks, out);
      break;
    case ControllerKind::WC:
      run_kind<WcController, WcControllerOf<L>>(setup, runs, truth, samples, sinks, out);
      break;
    case ControllerKind::MC:
      run_kind<McController, McControllerOf<L>>(setup, runs, truth, samples, sinks, out);
      break;
    case ControllerKind::SC:
      run_kind<ScController, ScControllerOf<L>>(setup, runs, truth, samples, sinks, out);
      break;
    case ControllerKind::PX4:  // not an AnyController: px4 flies an airframe in core/px4/
      break;
  }
}

}  // namespace

void lane_kernels::QUADTUNE_LANE_KERNEL(const SimSetup& setup, std::span<const LaneRun> runs,
                                        RunSummary* out) {
  for (std::size_t first = 0; first < runs.size(); first += W)
    run_part(setup, runs.subspan(first, std::min<std::size_t>(W, runs.size() - first)),
             out + first);
}

}  // namespace quadtune
