#include "app/simd_flag.hpp"

#include "app/command_registry.hpp"
#include "core/simd/lane_batch.hpp"

namespace quadtune::app {

void add_simd_flag(Command* cmd, std::string* value) {
  *value = "auto";
  cmd->add_option("--simd", *value,
                  "simulations in SIMD lanes, eight runs per batch: auto (the best instruction "
                  "set this machine has), avx512, avx2, sse4, baseline, or off (one run at a "
                  "time); results are identical bit for bit, only speed differs "
                  "(docs/model.md#simulations-in-lanes)")
      ->capture_default_str();
}

void apply_simd_flag(const std::string& value) {
  const auto t = parse_lane_target(value);
  if (!t)
    throw UsageError("--simd = " + value +
                     ": expected one of auto, avx512, avx2, sse4, baseline, off");
  if (auto why = lane_target_unavailable(*t)) throw UsageError("--simd = " + value + ": " + *why);
  set_lane_target(*t);
}

}  // namespace quadtune::app
