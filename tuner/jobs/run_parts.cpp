#include "tuner/jobs/run_parts.hpp"

#include <algorithm>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/null_sink.h>

namespace quadtune {

Eigen::VectorXd start_point(const JobSpec& job) {
  Eigen::VectorXd v(job.space.dim());
  const auto& names = job.base_gains.names;
  for (int i = 0; i < job.space.dim(); ++i) {
    const auto it = std::find(names.begin(), names.end(), job.space.names[static_cast<size_t>(i)]);
    v[i] = job.base_gains.values[static_cast<Eigen::Index>(it - names.begin())];
  }
  return job.space.to_unit(v).cwiseMax(0.0).cwiseMin(1.0);
}

std::shared_ptr<spdlog::logger> make_run_log(const RunDirectory& dir, bool to_file) {
  std::shared_ptr<spdlog::logger> log;
  if (to_file) {
    log = std::make_shared<spdlog::logger>(
        "tune", std::make_shared<spdlog::sinks::basic_file_sink_mt>(dir.log_file().string()));
  } else {
    log = std::make_shared<spdlog::logger>("tune", std::make_shared<spdlog::sinks::null_sink_mt>());
  }
  log->flush_on(spdlog::level::info);
  return log;
}

}  // namespace quadtune
