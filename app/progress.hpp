#pragma once
// Progress of a tuning run (and of a validation's runs) on stderr: a one-line bar on a terminal, plain lines (at most one
// every few seconds) otherwise, so logs of overnight runs stay readable.
#include <chrono>
#include <cstddef>
#include <string>

#include "tuner/jobs/tune_run.hpp"

namespace quadtune::app {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(std::string label, double plain_interval_s = 5.0);
  void operator()(const TuneProgress& p);
  void finish();

 private:
  std::string label_;
  bool tty_;
  double interval_;
  std::chrono::steady_clock::time_point last_;
  bool printed_ = false;
  bool open_line_ = false;
};

/// Progress of a batch of independent runs (a validation) on stderr, in the same style: a
/// bar with runs, rate and ETA on a terminal, plain lines otherwise (the first at once, then at
/// most one every few seconds, and the last).
class RunsProgressPrinter {
 public:
  explicit RunsProgressPrinter(std::string label, double plain_interval_s = 5.0);
  void operator()(std::size_t done, std::size_t total);
  void finish();

 private:
  std::string label_;
  bool tty_;
  double interval_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_ = false;
  bool open_line_ = false;
};

std::string format_duration(double seconds);

}  // namespace quadtune::app
