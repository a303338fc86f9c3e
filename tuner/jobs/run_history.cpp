#include "tuner/jobs/run_history.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace quadtune {

namespace {
constexpr const char* kHeader = "batch,generation,evaluations,best,median,elapsed_s";
}

HistoryWriter::HistoryWriter(const std::filesystem::path& file)
    : f_(std::fopen(file.c_str(), "w")) {
  if (!f_) throw std::runtime_error(file.string() + ": cannot write");
  std::fprintf(f_, "%s\n", kHeader);
}

HistoryWriter::~HistoryWriter() {
  if (f_) std::fclose(f_);
}

void HistoryWriter::append(const HistoryRow& r) {
  // Costs with 17 significant digits: a reader gets the exact doubles back.
  std::fprintf(f_, "%ld,%ld,%ld,%.17g,%.17g,%.3f\n", r.batch, r.generation, r.evaluations, r.best,
               r.median, r.elapsed_s);
  std::fflush(f_);
}

std::vector<HistoryRow> read_history(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  std::string line;
  if (!std::getline(in, line) || line != kHeader)
    throw std::runtime_error(file.string() + ":1: expected the header " + std::string(kHeader));
  std::vector<HistoryRow> rows;
  long n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::string cell[6];
    int got = 0;
    while (got < 6 && std::getline(ls, cell[got], ',')) ++got;
    try {
      if (got != 6) throw std::invalid_argument("columns");
      rows.push_back({std::stol(cell[0]), std::stol(cell[1]), std::stol(cell[2]), std::stod(cell[3]),
                      std::stod(cell[4]), std::stod(cell[5])});
    } catch (const std::exception&) {
      throw std::runtime_error(file.string() + ":" + std::to_string(n) +
                               ": expected six comma-separated numbers");
    }
  }
  return rows;
}

}  // namespace quadtune
