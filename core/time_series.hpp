#pragma once
// Recording: a SampleSink that keeps every grid sample (allocated once, at begin()), and
// the CSV writer for plots.
#include <filesystem>
#include <vector>

#include "core/simulation.hpp"

namespace quadtune {

class TimeSeries : public SampleSink {
 public:
  void begin(long samples) override { samples_.reserve(static_cast<size_t>(samples)); }
  void record(const Sample& s) override { samples_.push_back(s); }
  const std::vector<Sample>& samples() const { return samples_; }

 private:
  std::vector<Sample> samples_;
};

/// Columns: time, state, reference, errors, thrust and torques, rotor speeds, currents,
/// Pm, Pe, L(t). Written to a temporary file and renamed, so a failed run leaves nothing.
void write_time_series_csv(const std::filesystem::path& file, const std::vector<Sample>& samples);

/// The CSV header line (without newline).
const char* time_series_csv_header();

}  // namespace quadtune
