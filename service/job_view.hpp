#pragma once
// What a job record shows beyond its stored fields, the same in `quadtune status` and the
// dashboard: its elapsed time, its ETA now, and its JSON.
#include <optional>

#include <nlohmann/json.hpp>

#include "service/job_store.hpp"

namespace quadtune {

/// Since it started, until it finished or `now` [s]; nullopt before it started.
[[nodiscard]] std::optional<double> job_elapsed_s(const JobRecord& job, double now);

/// The run's own ETA, aged by the time since it was reported [s]; nullopt unless running with
/// one.
[[nodiscard]] std::optional<double> job_eta_s(const JobRecord& job, double now);

/// The job as `quadtune status --json` prints it, without the job text.
[[nodiscard]] nlohmann::json job_record_json(const JobRecord& job, double now);

}  // namespace quadtune
