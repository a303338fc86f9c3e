#pragma once
// history.csv, one row per optimizer record (per batch for cuckoo search, per group of
// evaluations for NLopt): the file a user plots and the study, the worker and the dashboard
// read back. One type and one reader, so the column order is known in one place.
//   batch,generation,evaluations,best,median,elapsed_s
#include <cstdio>
#include <filesystem>
#include <vector>

namespace quadtune {

struct HistoryRow {
  long batch = 0;
  long generation = 0;
  long evaluations = 0;
  double best = 0.0;       ///< best cost so far
  double median = 0.0;     ///< this batch's median cost
  double elapsed_s = 0.0;  ///< the run's wall time when the batch was evaluated [s]
};

/// Writes history.csv from the start (a resumed run rewrites it from its replayed batches),
/// flushing every row so a reader sees whole rows.
class HistoryWriter {
 public:
  /// Throws std::runtime_error when the file cannot be written.
  explicit HistoryWriter(const std::filesystem::path& file);
  ~HistoryWriter();
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;

  void append(const HistoryRow& row);

 private:
  std::FILE* f_ = nullptr;
};

/// Reads a history.csv; throws std::runtime_error naming the file and line when malformed.
std::vector<HistoryRow> read_history(const std::filesystem::path& file);

}  // namespace quadtune
