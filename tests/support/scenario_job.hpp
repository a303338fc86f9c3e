#pragma once
// A minimal PC job around one [[scenarios]] entry, for the tests of the scenario keys. The
// entry starts on line 6 of the text, which the tests' expected line numbers rely on.
#include <string>

#include "tuner/jobs/job.hpp"

namespace quadtune::testing {

inline std::string job_with(const std::string& scenario) {
  return "[controller]\nkind = \"pc\"\n[budget]\nmax_evaluations = 100\n[[scenarios]]\n" + scenario;
}

/// The JobError message of that job, or "" when it parses.
inline std::string error_of(const std::string& scenario) {
  try {
    (void)parse_job_text(job_with(scenario), "j.toml", ".");
  } catch (const JobError& e) {
    return e.what();
  }
  return "";
}

}  // namespace quadtune::testing
