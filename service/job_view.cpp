#include "service/job_view.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace quadtune {

namespace {

nlohmann::json opt(std::optional<double> v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

}  // namespace

std::optional<double> job_elapsed_s(const JobRecord& j, double now) {
  if (j.started_at <= 0) return std::nullopt;
  return (j.finished_at > 0 ? j.finished_at : now) - j.started_at;
}

std::optional<double> job_eta_s(const JobRecord& j, double now) {
  if (j.status != JobStatus::Running || !j.eta_s) return std::nullopt;
  return std::max(0.0, *j.eta_s - (now - j.progress_updated_at));
}

nlohmann::json job_record_json(const JobRecord& j, double now) {
  nlohmann::json o;
  o["id"] = j.id;
  o["name"] = j.name;
  o["status"] = job_status_name(j.status);
  o["priority"] = j.priority;
  o["created_at"] = j.created_at;
  o["started_at"] = j.started_at;
  o["finished_at"] = j.finished_at;
  o["attempts"] = j.attempts;
  o["progress_evaluations"] = j.progress_evaluations;
  o["planned_evaluations"] = j.planned_evaluations;
  o["best_cost"] = opt(j.best_cost);
  o["progress_updated_at"] = j.progress_updated_at;
  o["elapsed_s"] = opt(job_elapsed_s(j, now));
  o["eta_s"] = opt(job_eta_s(j, now));
  o["result_dir"] = j.result_dir;
  o["error"] = j.error;
  o["worker_id"] = j.worker_id;
  o["lease_expires_at"] = j.lease_expires_at;
  o["cancel_requested"] = j.cancel_requested;
  o["job_file"] = j.job_file;
  o["base_dir"] = j.base_dir;
  return o;
}

std::optional<ValidationVerdict> job_validation_verdict(const JobRecord& j) {
  if (j.result_dir.empty()) return std::nullopt;
  std::ifstream in(std::filesystem::path(j.result_dir) / "best.json", std::ios::binary);
  if (!in) return std::nullopt;
  const nlohmann::json best = nlohmann::json::parse(in, nullptr, false);
  if (!best.is_object() || !best.contains("validation")) return std::nullopt;
  return verdict_of_summary(best["validation"]);
}

nlohmann::json job_validation_json(const JobRecord& j) {
  const auto v = job_validation_verdict(j);
  return v ? verdict_summary_json(*v) : nlohmann::json(nullptr);
}

}  // namespace quadtune
