#pragma once
// Renderings of a run summary: JSON for machines, a few lines for people.
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/scenario.hpp"
#include "core/simulation.hpp"

namespace quadtune {

/// The scenario's identifying fields: task, traj, scenario, yaw, feedforward, actuator, seed...
nlohmann::json scenario_to_json(const Scenario& s);

/// rms{ex..epsi}, L, L_rms, the terms, currents, counts, status, timings.
nlohmann::json summary_to_json(const RunSummary& r);

/// A short human-readable block.
std::string summary_to_text(const RunSummary& r);

}  // namespace quadtune
