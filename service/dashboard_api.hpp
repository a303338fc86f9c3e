#pragma once
// The dashboard's JSON API (`quadtune serve`, docs/service.md#the-dashboard) as pure functions
// from the job store and a job's run directory to JSON: no sockets, so every answer is
// unit-tested on a test store. The HTTP side (service/dashboard_routes.hpp) only routes to them.
//
//   /api/jobs             jobs_json: one page of the queue, newest first, with counts per status
//   /api/jobs/N           job_detail_json: every field, the validation's verdict against the
//                         base gains, the result (best L, tuned against base gains, scenarios,
//                         validation summary and histogram), the log's end and what can be
//                         downloaded
//   /api/jobs/N/history   history_json: best-so-far L against evaluations and each batch's
//                         spread, downsampled to at most max_points points
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "service/job_store.hpp"

namespace quadtune {

/// One job as `quadtune status --json` prints it (the same fields), plus `display_status`
/// ("stopping" for a running job with a cancel requested) and `progress` (done / planned in
/// [0, 1], null when no plan is known).
nlohmann::json job_summary_json(const JobRecord& job, double now);

/// {"total", "offset", "limit", "counts": {status: n}, "jobs": [job_summary_json...]}.
nlohmann::json jobs_json(JobStore& store, const JobQuery& query, double now);

/// Everything the job page shows; nullopt when there is no such job. Files of the run
/// directory that are missing (a queued job, a run that has not finished) are null fields,
/// never errors; a file that cannot be read says so in `problems`.
std::optional<nlohmann::json> job_detail_json(JobStore& store, std::int64_t id, double now);

/// A run's history: {"rows", "downsampled", "points": [{"evaluations", "best", "median"}],
/// "spread": [{"evaluations", "min", "q1", "median", "q3", "max"}]}. Points come from
/// history.csv, the spread of each batch's costs from evaluations.log (history's median
/// alone when the log is absent). With more than max_points rows, rows are grouped into
/// max_points consecutive buckets: a point keeps its bucket's last best-so-far (the curve is
/// monotone, so nothing is lost at the bucket ends) and the spread keeps the bucket's extremes.
nlohmann::json history_json(const std::filesystem::path& result_dir, std::size_t max_points);

/// The default and the largest max_points of /api/jobs/N/history.
inline constexpr std::size_t kHistoryDefaultPoints = 600;
inline constexpr std::size_t kHistoryMaxPoints = 5000;

/// A file the job page offers for download, made from the run directory (never from a name
/// in the URL: `what` is one of the fixed names below).
struct Download {
  std::string filename;      ///< suggested name, e.g. "quick-pc-p2p-tuned.hpp"
  std::string content_type;  ///< e.g. "application/json"
  std::string body;
  /// Not empty: the export is refused (its validation failed, or the set is worse than its
  /// base gains) and this says why; the body is empty.
  std::string refused = {};
};

/// `what`: "best.json", "history.csv", or "export/<format>" with a format of
/// tuner/jobs/gain_export.hpp (json, csv, yaml, cpp, ros2, matlab). nullopt when the job has no
/// such file yet (or `what` is none of these).
std::optional<Download> job_download(const JobRecord& job, std::string_view what);

/// The last `max_lines` lines of a text file (read from at most its last 64 KiB); "" when absent.
std::string tail_of_file(const std::filesystem::path& file, std::size_t max_lines);

}  // namespace quadtune
