#pragma once
// One meaning per exit code, for every command (README.md#exit-codes, and each --help):
//   0    done
//   1    it ran, and a check or the run failed (a condition NOT MET, an optimizer failure,
//        an I/O error while running, a store that cannot be used, a job that does not exist)
//   2    bad input: nothing was run and nothing was written (flags, job file, gain file, an
//        output directory that holds another run)
//   75   the job store is busy: locked by another process for longer than the busy timeout;
//        nothing changed, try again (EX_TEMPFAIL)
//   128 + signal  stopped by SIGINT / SIGTERM (130 / 143) after checkpointing
// exit_code_for() is the single place that maps an exception to its code; CLI11's parse errors,
// which never leave the parser, are mapped by Command::parse (app/cli.cpp).
#include <exception>

namespace quadtune::app {

enum class ExitCode : int {
  Done = 0,
  Failed = 1,
  BadInput = 2,
  StoreBusy = 75,
};

constexpr int exit_code(ExitCode c) { return static_cast<int>(c); }

/// The code a command ends with when `e` escapes it: bad input (UsageError, JobError,
/// GainSetError, TuneRefused) -> 2; a busy store (JobStoreLocked, or a SQLite error with
/// SQLITE_BUSY / SQLITE_LOCKED) -> 75; anything else (TuneError "tuning failed", an I/O
/// error, a damaged store) -> 1.
[[nodiscard]] ExitCode exit_code_kind_for(const std::exception& e);
[[nodiscard]] inline int exit_code_for(const std::exception& e) {
  return exit_code(exit_code_kind_for(e));
}

/// The footer of every command's --help.
extern const char* const kExitCodesHelp;

}  // namespace quadtune::app
