#pragma once
// Where the overnight service keeps its state: $XDG_DATA_HOME/quadtune, or
// ~/.local/share/quadtune when XDG_DATA_HOME is unset, empty or relative (the XDG Base
// Directory spec says relative values are to be ignored). The job store is one file in it.
#include <filesystem>
#include <stdexcept>

namespace quadtune {

/// No state directory can be derived from the environment (neither XDG_DATA_HOME nor HOME).
struct StateDirError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads the environment on every call; does not create the directory (JobStore::open does).
[[nodiscard]] std::filesystem::path default_state_dir();

/// <state_dir>/jobs.sqlite3
[[nodiscard]] std::filesystem::path job_store_path(const std::filesystem::path& state_dir);

}  // namespace quadtune
