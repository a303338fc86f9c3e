#include "app/exit_codes.hpp"

#include "app/command_registry.hpp"
#include "core/gain_set.hpp"
#include "service/job_store.hpp"
#include "service/sqlite_db.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/run_directory.hpp"

namespace quadtune::app {

namespace {
template <class T>
bool is_a(const std::exception& e) {
  return dynamic_cast<const T*>(&e) != nullptr;
}
}  // namespace

ExitCode exit_code_kind_for(const std::exception& e) {
  if (is_a<JobStoreLocked>(e)) return ExitCode::StoreBusy;
  if (const auto* s = dynamic_cast<const sqlite::Error*>(&e); s && s->is_busy())
    return ExitCode::StoreBusy;
  if (is_a<UsageError>(e) || is_a<JobError>(e) || is_a<GainSetError>(e) || is_a<TuneRefused>(e))
    return ExitCode::BadInput;
  return ExitCode::Failed;
}

const char* const kExitCodesHelp =
    "Exit codes: 0 done; 1 ran, and a check or the run failed; 2 bad input (nothing run,\n"
    "nothing written); 75 the job store is busy (locked by another process; try again);\n"
    "130 / 143 stopped by SIGINT / SIGTERM after a checkpoint. See README.md#exit-codes.";

}  // namespace quadtune::app
