#include "app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace quadtune::app {

std::string format_duration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

ProgressPrinter::ProgressPrinter(std::string label, double plain_interval_s)
    : label_(std::move(label)), tty_(::isatty(2) != 0), interval_(plain_interval_s),
      last_(std::chrono::steady_clock::now()) {}

void ProgressPrinter::operator()(const TuneProgress& p) {
  for (const std::string& line : p.outside_lanes) std::fprintf(stderr, "%s note: %s\n", label_.c_str(), line.c_str());
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const bool done = p.planned_evaluations > 0 && p.evaluations >= p.planned_evaluations;
  if (tty_) {
    if (since < 0.1 && !done) return;
  } else if (printed_ && since < interval_ && !done) {
    return;
  }
  last_ = now;
  printed_ = true;
  char evals[64];
  if (p.planned_evaluations > 0)
    std::snprintf(evals, sizeof evals, "%ld/%ld evals", p.evaluations, p.planned_evaluations);
  else
    std::snprintf(evals, sizeof evals, "%ld evals", p.evaluations);
  char score[96];
  if (p.hypervolume)
    std::snprintf(score, sizeof score, "front %ld, hypervolume %.6g", p.front_size, *p.hypervolume);
  else
    std::snprintf(score, sizeof score, "best %.6g", p.best);
  char line[320];
  std::snprintf(line, sizeof line, "%s gen %ld | %s | %s | %.1f evals/s | ETA %s%s",
                label_.c_str(), p.generation, evals, score, p.evals_per_s,
                format_duration(p.eta_s).c_str(), p.replaying ? " | replaying checkpoint" : "");
  if (tty_) {
    std::string bar;
    if (p.planned_evaluations > 0) {
      const int width = 20;
      const int filled = static_cast<int>(width * std::min(1.0, double(p.evaluations) / p.planned_evaluations));
      bar.reserve(width + 3);
      bar.push_back('[');
      bar.append(static_cast<size_t>(filled), '#');
      bar.append(static_cast<size_t>(width - filled), '.');
      bar.append("] ");
    }
    std::fprintf(stderr, "\r\033[K%s%s", bar.c_str(), line);
    open_line_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  std::fflush(stderr);
}

namespace {
std::string bar_of(double fraction) {
  const int width = 20;
  const int filled = static_cast<int>(width * std::clamp(fraction, 0.0, 1.0));
  std::string bar;
  bar.reserve(width + 3);
  bar.push_back('[');
  bar.append(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(width - filled), '.');
  bar.append("] ");
  return bar;
}
}  // namespace

RunsProgressPrinter::RunsProgressPrinter(std::string label, double plain_interval_s)
    : label_(std::move(label)), tty_(::isatty(2) != 0), interval_(plain_interval_s),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void RunsProgressPrinter::operator()(std::size_t done, std::size_t total) {
  const auto now = std::chrono::steady_clock::now();
  if (done == 0) start_ = now;  // the runs start now (a tune reaches them after its search)
  const double since = std::chrono::duration<double>(now - last_).count();
  const bool finished = done >= total;
  if (tty_) {
    if (since < 0.1 && !finished) return;
  } else if (printed_ && since < interval_ && !finished) {
    return;
  }
  last_ = now;
  printed_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0.0 ? static_cast<double>(total - std::min(done, total)) / rate : -1.0;
  char line[256];
  std::snprintf(line, sizeof line, "%s %zu/%zu runs | %.1f runs/s | ETA %s", label_.c_str(), done,
                total, rate, format_duration(eta).c_str());
  if (tty_) {
    const std::string bar = bar_of(total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
    std::fprintf(stderr, "\r\033[K%s%s", bar.c_str(), line);
    open_line_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  std::fflush(stderr);
}

void RunsProgressPrinter::finish() {
  if (open_line_) std::fprintf(stderr, "\n");
  open_line_ = false;
}

void ProgressPrinter::finish() {
  if (open_line_) std::fprintf(stderr, "\n");
  open_line_ = false;
}

}  // namespace quadtune::app
