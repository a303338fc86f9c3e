#include "tuner/jobs/run_directory.hpp"

#include <fstream>
#include <sstream>

#include "tuner/evaluation/checkpoint.hpp"

namespace quadtune {

namespace fs = std::filesystem;

namespace {
std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

RunDirectory RunDirectory::start(const fs::path& dir, const std::string& job_text) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw TuneRefused("output directory " + dir.string() +
                      " already exists; continue it with --resume or choose another with --out");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw TuneError(dir.string() + ": cannot create the output directory: " + ec.message());
  RunDirectory d(dir);
  write_file_atomically(d.job_file(), job_text);
  return d;
}

RunDirectory RunDirectory::resume(const fs::path& dir, const std::string& job_text) {
  RunDirectory d(dir);
  if (!fs::exists(EvaluationLog::checkpoint_file(dir)))
    throw TuneRefused(dir.string() + ": no checkpoint to resume from (checkpoint.json missing)");
  if (read_text(d.job_file()) != job_text)
    throw TuneRefused(dir.string() + ": the job file differs from the one this run started with (" +
                      d.job_file().string() + "); a resumed run must use the same job");
  if (fs::exists(d.best_file()))
    throw TuneRefused(dir.string() + ": this run has already finished (best.json exists)");
  return d;
}

void RunDirectory::write_summary(const nlohmann::json& j) const {
  write_file_atomically(summary_file(), j.dump(2) + "\n");
}

void RunDirectory::write_best(const nlohmann::json& j) const {
  write_file_atomically(best_file(), j.dump(2) + "\n");
}

nlohmann::json read_best_json(const fs::path& dir) {
  const fs::path f = dir / "best.json";
  std::ifstream in(f);
  if (!in) throw std::runtime_error(f.string() + ": cannot read");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object()) throw std::runtime_error(f.string() + ": not a JSON object");
  return j;
}

}  // namespace quadtune
