#pragma once
// A px4 run for machines and people: the metrics as JSON under their names
// (docs/px4.md#metrics), a few lines of text, and the time series as CSV in the layout of
// PX4's own reference runs.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/px4/px4_run.hpp"

namespace quadtune::px4 {

/// pos_rms ... L, alloc_saturated_frac, diverged, t_div, T_flown, the hover thrust used and the
/// final state; step_overshoot only for px4-step.
[[nodiscard]] nlohmann::json metrics_to_json(const Px4Metrics& m);
[[nodiscard]] std::string metrics_to_text(const Px4Metrics& m);
/// Columns t, x..z, vx..vz, roll/pitch/yaw_deg, qw..qz, p q r, references, e_norm, W1..4,
/// wcmd1..4, u1..4, thrust_sp, thrust_alloc, tq_*, rate_sp_*, att_err_deg, sat. Written to a
/// temporary file and renamed, so a reader never sees half of it.
void write_px4_csv(const std::filesystem::path& file, const std::vector<Px4Sample>& rows);

}  // namespace quadtune::px4
