#pragma once
// Helpers shared by the tests that drive the quadtune executable.
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fcntl.h>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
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

/// What a shared run depends on besides the executable: the contents of these files (a
/// directory stands for every file under it) and a text (e.g. a job written by the test).
struct RunInputs {
  std::vector<std::filesystem::path> files;
  std::string text;
};

/// FNV-1a (64 bit), to key a shared run on its inputs.
inline void fnv1a(std::uint64_t& h, const std::string& bytes) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  h = (h ^ 0xffu) * 1099511628211ull;  // a separator, so that "ab"+"c" differs from "a"+"bc"
}

/// A hex digest of the executable (size and modification time to the nanosecond) and of the
/// inputs (each file's path and contents, then the text).
inline std::string run_inputs_digest(const RunInputs& in) {
  namespace fs = std::filesystem;
  std::uint64_t h = 14695981039346656037ull;
  struct stat st {};
  ::stat(QUADTUNE_BINARY, &st);
  fnv1a(h, std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) + "." +
               std::to_string(st.st_mtim.tv_nsec));
  std::vector<fs::path> files;
  for (const fs::path& p : in.files) {
    if (fs::is_directory(p)) {
      for (const auto& e : fs::recursive_directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.push_back(p);  // a missing file hashes as empty; the run itself then fails
    }
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    fnv1a(h, f.string());
    fnv1a(h, read_file(f));
  }
  fnv1a(h, in.text);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

/// The output of an expensive run shared by every test process of one build: CTest runs each
/// test in a process of its own, so a suite's expensive set-up would otherwise repeat per
/// test. The first process to take the lock runs `make(dir)`; the others wait and reuse it.
/// Keyed by the executable and by `inputs` (run_inputs_digest), so a rebuild or an edited
/// input runs it again. The result is kept for later processes only when `make` returned
/// without a failure (no failed ASSERT/EXPECT, no exception): a broken run is redone by the
/// next process instead of being reused.
inline std::filesystem::path shared_run(const std::string& key, const RunInputs& inputs,
                                        const std::function<void(const std::filesystem::path&)>& make) {
  namespace fs = std::filesystem;
  const fs::path cache = fs::path(QUADTUNE_BINARY).parent_path() / "test-cache";
  fs::create_directories(cache);
  const fs::path dir = cache / (key + "-" + run_inputs_digest(inputs));
  const int fd = ::open((dir.string() + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(dir.string() + ".lock: cannot open");
  struct Unlock {
    int fd;
    ~Unlock() {
      ::flock(fd, LOCK_UN);
      ::close(fd);
    }
  } unlock{fd};
  ::flock(fd, LOCK_EX);
  if (!fs::exists(dir / ".complete")) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const bool clean_before = !::testing::Test::HasFailure();
    make(dir);  // an exception leaves no marker
    if (clean_before && !::testing::Test::HasFailure()) write_file(dir / ".complete", "");
  }
  return dir;
}

/// `quadtune reproduce --quick --threads 2` of the shipped data, made once per build and
/// shared (shared_run) by the tests that read it: the study is in <returned>/full, the job
/// store its report is registered in (--state) in <returned>/state.
inline std::filesystem::path quick_study() {
  return shared_run("reproduce-quick", {{source_path("data")}, ""}, [](const std::filesystem::path& d) {
    const auto r = run_quadtune("reproduce --quick --quiet --threads 2 --out " + (d / "full").string() +
                                " --state " + (d / "state").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  });
}

}  // namespace quadtune::testing
