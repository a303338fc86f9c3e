#include "tuner/evaluation/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace quadtune {

std::uint64_t hash_points(const std::vector<Eigen::VectorXd>& points) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const Eigen::VectorXd& p : points) {
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      unsigned char bytes[sizeof(double)];
      const double v = p[i];
      std::memcpy(bytes, &v, sizeof v);
      for (unsigned char c : bytes) {
        h ^= c;
        h *= 0x100000001b3ull;
      }
    }
  }
  return h;
}

namespace {
[[noreturn]] void io_error(const std::filesystem::path& f, const char* what) {
  throw std::runtime_error(f.string() + ": " + what + ": " + std::strerror(errno));
}

void fsync_dir(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

void write_file_atomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) io_error(tmp, "cannot create");
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      io_error(tmp, "write failed");
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    io_error(tmp, "fsync failed");
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), file.c_str()) != 0) io_error(file, "rename failed");
  fsync_dir(file.parent_path());
}

EvaluationLog::EvaluationLog(const std::filesystem::path& dir, bool resume, std::size_t values_per_point)
    : dir_(dir), stride_(values_per_point == 0 ? 1 : values_per_point) {
  const auto log_path = log_file(dir);
  if (resume) {
    std::ifstream cin(checkpoint_file(dir));
    if (!cin) throw std::runtime_error(checkpoint_file(dir).string() + ": no checkpoint to resume from");
    nlohmann::json c;
    try {
      cin >> c;
    } catch (const std::exception& e) {
      throw std::runtime_error(checkpoint_file(dir).string() + ": unreadable checkpoint: " + e.what());
    }
    const long want_batches = c.at("batches").get<long>();
    const long want_bytes = c.at("log_bytes").get<long>();
    std::ifstream lin(log_path, std::ios::binary);
    if (!lin && want_batches > 0) throw std::runtime_error(log_path.string() + ": missing evaluation log");
    std::string content(static_cast<size_t>(want_bytes), '\0');
    lin.read(content.data(), want_bytes);
    if (lin.gcount() != want_bytes)
      throw std::runtime_error(log_path.string() + ": shorter than the checkpoint says (" +
                               std::to_string(lin.gcount()) + " of " + std::to_string(want_bytes) +
                               " bytes)");
    std::istringstream ls(content);
    std::string line;
    while (std::getline(ls, line)) {
      std::istringstream in(line);
      LoggedBatch b;
      size_t n = 0;
      in >> std::hex >> b.points_hash >> std::dec >> b.elapsed_s >> n;
      b.costs.resize(n);
      for (double& c2 : b.costs) in >> c2;
      if (!in) throw std::runtime_error(log_path.string() + ": corrupt line " + std::to_string(replay_.size() + 1));
      replay_.push_back(std::move(b));
    }
    if (static_cast<long>(replay_.size()) != want_batches)
      throw std::runtime_error(log_path.string() + ": holds " + std::to_string(replay_.size()) +
                               " batches, the checkpoint says " + std::to_string(want_batches));
    // Drop any tail written after the last checkpoint, then append from there.
    std::filesystem::resize_file(log_path, static_cast<std::uintmax_t>(want_bytes));
    bytes_ = want_bytes;
    batches_ = want_batches;
    for (const LoggedBatch& b : replay_) {
      evaluations_ += static_cast<long>(b.costs.size() / stride_);
      if (stride_ == 1)
        for (double c2 : b.costs)
          if (!best_ || c2 < *best_) best_ = c2;
    }
  } else {
    std::ofstream(log_path, std::ios::trunc).close();
  }
  log_ = std::fopen(log_path.c_str(), "ab");
  if (!log_) io_error(log_path, "cannot open for appending");
}

EvaluationLog::~EvaluationLog() {
  if (log_) std::fclose(log_);
}

void EvaluationLog::append(const LoggedBatch& b) {
  std::string line;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%016llx %.6f %zu", static_cast<unsigned long long>(b.points_hash),
                b.elapsed_s, b.costs.size());
  line += buf;
  for (double c : b.costs) {
    std::snprintf(buf, sizeof buf, " %.17g", c);
    line += buf;
    if (stride_ == 1 && (!best_ || c < *best_)) best_ = c;
  }
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), log_) != line.size())
    io_error(log_file(dir_), "write failed");
  bytes_ += static_cast<long>(line.size());
  ++batches_;
  evaluations_ += static_cast<long>(b.costs.size() / stride_);
}

void EvaluationLog::checkpoint(const nlohmann::json& extra) {
  if (std::fflush(log_) != 0 || ::fsync(::fileno(log_)) != 0) io_error(log_file(dir_), "flush failed");
  nlohmann::json c;
  c["schema"] = "quadtune-checkpoint/1";
  c["batches"] = batches_;
  c["log_bytes"] = bytes_;
  c["evaluations"] = evaluations_;
  if (best_) c["best_cost"] = *best_;
  c["state"] = extra;
  write_file_atomically(checkpoint_file(dir_), c.dump(2) + "\n");
}

}  // namespace quadtune
