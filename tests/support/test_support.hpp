#pragma once
// Helpers shared by the tests that drive the quadtune executable.
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fcntl.h>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace quadtune::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// A fresh empty directory under the system temp folder, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::string tmpl = (std::filesystem::temp_directory_path() / ("quadtune-" + tag + "-XXXXXX")).string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

/// Runs `QUADTUNE_BINARY args` through the shell; stdout and stderr captured apart.
inline CommandResult run_quadtune(const std::string& args) {
  TempDir tmp("cmd");
  const std::string cmd = std::string("'") + QUADTUNE_BINARY + "' " + args + " >'" +
                          (tmp / "out").string() + "' 2>'" + (tmp / "err").string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(tmp / "out");
  r.err = read_file(tmp / "err");
  return r;
}

inline std::string source_path(const std::string& rel) {
  return (std::filesystem::path(QUADTUNE_SOURCE_DIR) / rel).string();
}

/// The output of an expensive run shared by every test process of one build: CTest runs each
/// test in a process of its own, so a suite's expensive set-up would otherwise repeat per
/// test. The first process to take the lock runs `make(dir)`; the others wait and reuse it.
/// Keyed by the executable's modification time, so a rebuild runs it again.
inline std::filesystem::path shared_run(const std::string& key,
                                        const std::function<void(const std::filesystem::path&)>& make) {
  namespace fs = std::filesystem;
  struct stat st {};
  ::stat(QUADTUNE_BINARY, &st);
  const fs::path cache = fs::path(QUADTUNE_BINARY).parent_path() / "test-cache";
  fs::create_directories(cache);
  const fs::path dir = cache / (key + "-" + std::to_string(st.st_mtime));
  const int fd = ::open((dir.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
  ::flock(fd, LOCK_EX);
  if (!fs::exists(dir / ".complete")) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    make(dir);
    write_file(dir / ".complete", "");
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  return dir;
}

}  // namespace quadtune::testing
