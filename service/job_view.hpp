#pragma once
// What a job record shows beyond its stored fields, the same in `quadtune status`, `results`
// and the dashboard: its elapsed time, its ETA now, its JSON and its validation's verdict.
#include <optional>

#include <nlohmann/json.hpp>

#include "service/job_store.hpp"
#include "tuner/robust/validation_verdict.hpp"

namespace quadtune {

/// Since it started, until it finished or `now` [s]; nullopt before it started.
[[nodiscard]] std::optional<double> job_elapsed_s(const JobRecord& job, double now);

/// The run's own ETA, aged by the time since it was reported [s]; nullopt unless running with
/// one.
[[nodiscard]] std::optional<double> job_eta_s(const JobRecord& job, double now);

/// The job as `quadtune status --json` prints it, without the job text.
[[nodiscard]] nlohmann::json job_record_json(const JobRecord& job, double now);

/// The verdict of a finished job's held-out validation against its base gains, from the
/// `validation` its best.json carries (tuner/robust/validation_verdict.hpp: recomputed from the
/// figures); nullopt when the job has no best.json or it carries no validation.
[[nodiscard]] std::optional<ValidationVerdict> job_validation_verdict(const JobRecord& job);

/// verdict_summary_json of that verdict, or null.
[[nodiscard]] nlohmann::json job_validation_json(const JobRecord& job);

}  // namespace quadtune
