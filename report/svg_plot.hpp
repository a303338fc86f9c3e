#pragma once
// Line plots as self-contained SVG text: no fonts, scripts, images or links outside the
// element, so a report that inlines them opens in a browser without a network.
//
// Mapping from data to pixels, for a plot box [left, left + W] x [top, top + H]:
//   linear:  px = left + W (x - lo) / (hi - lo)
//   log:     px = left + W (log10 x - log10 lo) / (log10 hi - log10 lo)
// and y the same way, flipped (py = top + H - ...). Ticks on a linear axis are k * step with
// step = {1, 2, 5} x 10^n, the smallest giving at most `max_ticks` ticks. A log axis has
// majors at 10^k and minors at {2..9} x 10^k (under two decades: majors at 1, 2 and 5 x 10^k).
// A free axis end lies `margin` of the data span beyond the data.
//
// Points that are not finite, or not positive on a log axis, are skipped and break the line.
// A run of more than `decimate_above` points is reduced to first/min/max/last per pixel
// column when its x only grows (a time series), otherwise to points at least half a pixel
// apart, so a 30 000-sample series costs a few thousand points and keeps its peaks.
// Lines are clipped to the plot box geometrically (Liang-Barsky), so no clip-path ids are
// needed and several plots can share one HTML page.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune::report {

struct Series {
  std::string label;         ///< legend text; empty leaves the series out of the legend
  std::vector<double> x, y;  ///< same length; non-finite points break the line
  std::string color;         ///< any SVG colour; empty takes the next palette colour
  double width = 1.5;        ///< stroke width [px]
  bool dashed = false;
  bool markers = false;      ///< a small circle at every (kept) point
  bool line = true;          ///< false: markers only (a scatter: a front's projection)

  /// Empty when usable; otherwise e.g. "series 'L(t)': x has 3 points, y has 4".
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct Axis {
  std::string label;
  bool log = false;                ///< base-10 logarithmic
  std::optional<double> min, max;  ///< fixed limits; unset ones follow the data
  /// Fraction of the data span (of its log10 on a log axis) added beyond each free end, so
  /// that extreme samples stay off the frame; 0 fits the data exactly (e.g. a time axis).
  double margin = 0.04;
};

enum class LegendPosition { top_right, top_left, bottom_right, bottom_left, outside_right };

struct PlotOptions {
  std::string title;
  Axis x, y;
  int width = 640;              ///< whole SVG [px]
  int height = 400;             ///< whole SVG [px]
  bool legend = true;           ///< drawn when at least one series has a label
  LegendPosition legend_position = LegendPosition::top_right;
  bool equal_aspect = false;    ///< one data unit is as long on x as on y (x-y trajectories)
  int max_ticks = 7;            ///< upper bound of major ticks on a linear axis
  std::size_t decimate_above = 4000;  ///< runs longer than this are decimated

  /// Empty when usable; otherwise e.g. "plot.width = 50: must be between 160 and 10000".
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// One panel of a grid figure.
struct Panel {
  PlotOptions options;
  std::vector<Series> series;
};

/// Okabe & Ito (2008) colours, safe for the common colour-vision deficiencies; series take
/// them in order and wrap around.
[[nodiscard]] std::span<const std::string_view> palette();

/// Escapes &, <, >, " and ' for XML text and attribute values (double- or single-quoted).
/// Control characters other than tab, LF and CR, which XML 1.0 forbids, become U+FFFD.
[[nodiscard]] std::string xml_escape(std::string_view text);

struct Ticks {
  std::vector<double> major;
  std::vector<double> minor;  ///< log axes only
  double step = 0.0;          ///< linear: distance between majors; log: decades between them
};

/// The 1-2-5 step for `span` split into at most `max_ticks - 1` intervals (`max_ticks` >= 2).
[[nodiscard]] double nice_step(double span, int max_ticks);

/// Majors k * step inside [lo, hi] (ends included within rounding), step from nice_step.
[[nodiscard]] Ticks linear_ticks(double lo, double hi, int max_ticks = 7);

/// Majors at the decades inside [lo, hi] (0 < lo < hi), every `step`-th decade when there
/// are more than 10; minors at 2..9 x 10^k while at most 6 decades are shown.
[[nodiscard]] Ticks log_ticks(double lo, double hi);

/// A tick label: fixed notation with as many decimals as `step` needs, U+2212 for minus,
/// scientific ("2.5e6") when |v| >= 1e6 or step < 1e-4; never "-0".
[[nodiscard]] std::string format_tick(double value, double step);

/// Indices of the points kept when (x, y), with x non-decreasing, is split into `buckets`
/// equal x intervals between x.front() and x.back(): per interval the first, the last, the
/// lowest and the highest point, in their original order. Returns all indices when
/// x.size() <= 4 * buckets.
[[nodiscard]] std::vector<std::size_t> decimate_min_max(std::span<const double> x,
                                                        std::span<const double> y,
                                                        std::size_t buckets);

/// A complete <svg xmlns="http://www.w3.org/2000/svg" ...> element. Throws
/// std::invalid_argument with the validate() text of the options or of a series.
[[nodiscard]] std::string render_svg(const PlotOptions& options, const std::vector<Series>& series);

/// Several plots in one <svg>, laid out row by row `columns` wide; each panel keeps its own
/// width and height, a row is as tall as its tallest panel. An optional title spans the top.
[[nodiscard]] std::string render_grid(const std::vector<Panel>& panels, int columns,
                                      std::string_view title = {});

}  // namespace quadtune::report
