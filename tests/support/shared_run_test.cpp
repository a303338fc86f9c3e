// testing::shared_run: a cached run is reused only for the same inputs, and a run that did
// not finish is not reused.
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace fs = std::filesystem;
using quadtune::testing::RunInputs;
using quadtune::testing::shared_run;
using quadtune::testing::TempDir;
using quadtune::testing::write_file;

namespace {

// A key of this process only, so that parallel test processes do not share the entries.
class SharedRun : public ::testing::Test {
 protected:
  ~SharedRun() override {
    const fs::path cache = fs::path(QUADTUNE_BINARY).parent_path() / "test-cache";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(cache, ec))
      if (e.path().filename().string().rfind(key_, 0) == 0) fs::remove_all(e.path(), ec);
  }
  const std::string key_ = "shared-run-test-" + std::to_string(::getpid());
  TempDir tmp_{"shared-run"};
};

TEST_F(SharedRun, RunsOnceForTheSameInputsAndAgainWhenAnInputFileOrTheTextChanges) {
  write_file(tmp_ / "job.toml", "a = 1\n");
  const RunInputs inputs{{tmp_ / "job.toml"}, "text"};
  int runs = 0;
  const auto make = [&](const fs::path& d) {
    ++runs;
    write_file(d / "out", "made");
  };
  const fs::path first = shared_run(key_, inputs, make);
  EXPECT_EQ(shared_run(key_, inputs, make), first);
  EXPECT_EQ(runs, 1);
  EXPECT_TRUE(fs::exists(first / "out"));

  EXPECT_NE(shared_run(key_, {{tmp_ / "job.toml"}, "other text"}, make), first);
  EXPECT_EQ(runs, 2);
  write_file(tmp_ / "job.toml", "a = 2\n");
  EXPECT_NE(shared_run(key_, inputs, make), first);
  EXPECT_EQ(runs, 3);
}

TEST_F(SharedRun, ADirectoryInputStandsForEveryFileUnderIt) {
  fs::create_directories(tmp_ / "data" / "gains");
  write_file(tmp_ / "data" / "gains" / "pc.json", "{}");
  const RunInputs inputs{{tmp_ / "data"}, ""};
  int runs = 0;
  const auto make = [&](const fs::path&) { ++runs; };
  const fs::path first = shared_run(key_, inputs, make);
  EXPECT_EQ(shared_run(key_, inputs, make), first);
  write_file(tmp_ / "data" / "gains" / "pc.json", "{\"edited\": true}");
  EXPECT_NE(shared_run(key_, inputs, make), first);
  EXPECT_EQ(runs, 2);
}

TEST_F(SharedRun, ARunThatThrewIsRunAgainAndLeavesTheLockFree) {
  const RunInputs inputs{{}, "throws"};
  EXPECT_THROW(shared_run(key_, inputs, [](const fs::path&) { throw std::runtime_error("broken"); }),
               std::runtime_error);
  int runs = 0;
  const fs::path dir = shared_run(key_, inputs, [&](const fs::path&) { ++runs; });  // no deadlock
  EXPECT_EQ(runs, 1);
  EXPECT_TRUE(fs::exists(dir / ".complete"));
}

}  // namespace
