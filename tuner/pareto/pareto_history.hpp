#pragma once
// history.csv of a Pareto run, one row per generation:
//   generation,evaluations,hypervolume,front_size,feasible,elapsed_s,ref_<objective>...
// The reference point the hypervolume is measured against is repeated on every row, so that
// one row says everything needed to compare it with another run's.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tuner/pareto/pareto_optimizer.hpp"

namespace quadtune {

struct ParetoHistoryRow {
  ParetoRecord record;
  std::vector<double> reference;
};

class ParetoHistoryWriter {
 public:
  /// `objectives`: the names the reference columns take (ref_tracking, ...). Throws
  /// std::runtime_error when the file cannot be written.
  ParetoHistoryWriter(const std::filesystem::path& file, std::vector<std::string> objectives);
  ~ParetoHistoryWriter();
  ParetoHistoryWriter(const ParetoHistoryWriter&) = delete;
  ParetoHistoryWriter& operator=(const ParetoHistoryWriter&) = delete;

  /// One row, flushed (a reader never sees half of one).
  void append(const ParetoRecord& r, const std::vector<double>& reference);

 private:
  std::FILE* f_ = nullptr;
  std::filesystem::path file_;
  std::size_t objectives_ = 0;
};

/// Whether a history.csv is a Pareto run's (its header starts with "generation,evaluations,hypervolume").
[[nodiscard]] bool is_pareto_history(const std::filesystem::path& file);

/// Reads a Pareto history.csv; throws std::runtime_error naming the file and line when malformed.
[[nodiscard]] std::vector<ParetoHistoryRow> read_pareto_history(const std::filesystem::path& file);

}  // namespace quadtune
