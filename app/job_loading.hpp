#pragma once
// `tune` and `submit` load a job file the same way, so a job that is queued can run and both
// report a bad file with the same message (exit 2).
#include "app/command_registry.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune::app {

inline JobFile load_job_or_usage_error(const std::string& file) {
  try {
    return load_job_file(file);
  } catch (const JobError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace quadtune::app
