#include "tuner/pareto/pareto_history.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace quadtune {

namespace {
constexpr const char* kHead = "generation,evaluations,hypervolume,front_size,feasible,elapsed_s";
}

ParetoHistoryWriter::ParetoHistoryWriter(const std::filesystem::path& file, std::vector<std::string> objectives)
    : file_(file), objectives_(objectives.size()) {
  f_ = std::fopen(file.c_str(), "w");
  if (!f_) throw std::runtime_error(file.string() + ": cannot write");
  std::string head = kHead;
  for (const std::string& n : objectives) head += ",ref_" + n;
  std::fprintf(f_, "%s\n", head.c_str());
  std::fflush(f_);
}

ParetoHistoryWriter::~ParetoHistoryWriter() {
  if (f_) std::fclose(f_);
}

void ParetoHistoryWriter::append(const ParetoRecord& r, const std::vector<double>& reference) {
  std::fprintf(f_, "%ld,%ld,%.17g,%ld,%ld,%.6f", r.generation, r.evaluations, r.hypervolume, r.front_size,
               r.feasible, r.elapsed_s);
  for (std::size_t i = 0; i < objectives_; ++i)
    std::fprintf(f_, ",%.17g", i < reference.size() ? reference[i] : 0.0);
  std::fprintf(f_, "\n");
  if (std::fflush(f_) != 0) throw std::runtime_error(file_.string() + ": write failed");
}

bool is_pareto_history(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string head;
  return in && std::getline(in, head) && head.starts_with(kHead);
}

std::vector<ParetoHistoryRow> read_pareto_history(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  std::string line;
  if (!std::getline(in, line) || !line.starts_with(kHead))
    throw std::runtime_error(file.string() + ":1: not a Pareto run's history (expected the header " +
                             std::string(kHead) + ",ref_...)");
  std::size_t refs = 0;
  for (std::size_t p = std::string(kHead).size(); (p = line.find(",ref_", p)) != std::string::npos; ++p) ++refs;
  std::vector<ParetoHistoryRow> rows;
  long n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    ParetoHistoryRow row;
    ParetoRecord& r = row.record;
    s >> r.generation >> r.evaluations >> r.hypervolume >> r.front_size >> r.feasible >> r.elapsed_s;
    row.reference.resize(refs);
    for (double& v : row.reference) s >> v;
    if (!s) throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": malformed row");
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace quadtune
