#include "service/state_dir.hpp"

#include <cstdlib>
#include <string>

namespace quadtune {

std::filesystem::path default_state_dir() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg != nullptr && *xdg != '\0') {
    const std::filesystem::path base(xdg);
    if (base.is_absolute()) return base / "quadtune";
  }
  const char* home = std::getenv("HOME");
  if (home == nullptr || *home == '\0') {
    throw StateDirError(
        "cannot locate quadtune's state directory: neither XDG_DATA_HOME nor HOME is set; "
        "set one of them or give the state directory explicitly");
  }
  return std::filesystem::path(home) / ".local" / "share" / "quadtune";
}

std::filesystem::path job_store_path(const std::filesystem::path& state_dir) {
  return state_dir / "jobs.sqlite3";
}

}  // namespace quadtune
