// `quadtune evaluate` as a pipe: an external optimizer keeps one process open, writes a
// generation, reads its answers, then writes the next (docs/optimizers.md#quadtune-as-an-objective).
#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

/// `quadtune evaluate ARGS` with its stdin and stdout as pipes held by the test.
class EvaluateProcess {
 public:
  explicit EvaluateProcess(const std::vector<std::string>& args, const std::string& stderr_file) {
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(in[0], 0);
      dup2(out[1], 1);
      if (!freopen(stderr_file.c_str(), "w", stderr)) _exit(127);
      close(in[1]);
      close(out[0]);
      std::vector<char*> argv{const_cast<char*>(QUADTUNE_BINARY)};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(QUADTUNE_BINARY, argv.data());
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    to_child_ = in[1];
    from_child_ = out[0];
  }
  ~EvaluateProcess() {
    close_input();
    if (from_child_ >= 0) close(from_child_);
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  void write(const std::string& text) {
    ASSERT_EQ(::write(to_child_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  }
  void close_input() {
    if (to_child_ >= 0) close(to_child_);
    to_child_ = -1;
  }
  /// The next line of output, or "" if none comes within `timeout` (the process waits for
  /// input it already has: the behaviour under test).
  std::string read_line(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return "";
      pollfd p{from_child_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
      char chunk[4096];
      const ssize_t n = ::read(from_child_, chunk, sizeof chunk);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<size_t>(n));
    }
  }
  int wait() {
    int status = 0;
    waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int to_child_ = -1, from_child_ = -1;
  std::string buffer_;
};

class EvaluatePipe : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto space = run_quadtune("evaluate --job " + job_ + " --space");
    ASSERT_EQ(space.exit_code, 0) << space.err;
    // Two different points inside the bounds: the geometric middle and a third of the way.
    nlohmann::json mid = nlohmann::json::array(), third = nlohmann::json::array();
    for (const auto& g : nlohmann::json::parse(space.out)) {
      const double lo = g["lower"], hi = g["upper"];
      mid.push_back(std::sqrt(lo * hi));
      third.push_back(lo + (hi - lo) / 3.0);
    }
    vectors_ = {mid.dump(), third.dump(), third.dump(), mid.dump()};
  }
  const std::string job_ = source_path("data/jobs/paper-pc-p2p.toml");  // a fast nominal job
  std::vector<std::string> vectors_;
  TempDir dir_{"evaluate-pipe"};
};

TEST_F(EvaluatePipe, AnswersEachChunkBeforeTheNextIsWrittenAndEqualsAOneShotRun) {
  EvaluateProcess p({"evaluate", "--job", job_, "--chunk", "2", "--threads", "2"}, (dir_ / "err").string());
  std::vector<std::string> answers;
  for (int gen = 0; gen < 2; ++gen) {
    p.write(vectors_[2 * gen] + "\n" + vectors_[2 * gen + 1] + "\n");
    for (int k = 0; k < 2; ++k) {
      const std::string line = p.read_line(std::chrono::seconds(120));
      ASSERT_FALSE(line.empty()) << "no answer to a complete chunk while the input stays open";
      EXPECT_EQ(nlohmann::json::parse(line)["line"], 2 * gen + k + 1);
      answers.push_back(line);
    }
  }
  p.close_input();
  EXPECT_EQ(p.read_line(std::chrono::seconds(60)), "") << "nothing more after the input ends";
  EXPECT_EQ(p.wait(), 0) << testing::read_file(dir_ / "err");

  // The same vectors from a file, in one chunk and on one thread: the same answers, bit for bit.
  std::string text;
  for (const auto& v : vectors_) text += v + "\n";
  write_file(dir_ / "all.jsonl", text);
  const auto once = run_quadtune("evaluate --job " + job_ + " --input " + (dir_ / "all.jsonl").string() + " --threads 1");
  ASSERT_EQ(once.exit_code, 0) << once.err;
  std::string piped;
  for (const auto& a : answers) piped += a + "\n";
  EXPECT_EQ(piped, once.out);
}

TEST_F(EvaluatePipe, APartialLastChunkIsAnsweredAtTheEndOfInput) {
  EvaluateProcess p({"evaluate", "--job", job_, "--chunk", "3"}, (dir_ / "err").string());
  p.write(vectors_[0] + "\n");
  EXPECT_EQ(p.read_line(std::chrono::seconds(2)), "") << "a chunk of 3 is answered when complete";
  p.close_input();
  const std::string line = p.read_line(std::chrono::seconds(120));
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(nlohmann::json::parse(line)["line"], 1);
  EXPECT_EQ(p.wait(), 0);
}

TEST_F(EvaluatePipe, ABadLineExitsTwoBeforeItsChunkRunsAndEarlierAnswersStand) {
  EvaluateProcess p({"evaluate", "--job", job_, "--chunk", "2"}, (dir_ / "err").string());
  p.write(vectors_[0] + "\n" + vectors_[1] + "\n");
  ASSERT_FALSE(p.read_line(std::chrono::seconds(120)).empty());
  ASSERT_FALSE(p.read_line(std::chrono::seconds(120)).empty());
  p.write(vectors_[2] + "\n[1, 2]\n");
  EXPECT_EQ(p.read_line(std::chrono::seconds(60)), "") << "no answer from a chunk with a bad line";
  EXPECT_EQ(p.wait(), 2);
  const std::string err = testing::read_file(dir_ / "err");
  EXPECT_NE(err.find("<stdin>:4: an array of 2 values; the job has"), std::string::npos) << err;
}

}  // namespace
}  // namespace quadtune
