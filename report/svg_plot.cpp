#include "report/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace quadtune::report {

namespace {

constexpr std::string_view kFontFamily =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif";
constexpr double kTickFont = 11.0;    // [px]
constexpr double kLabelFont = 12.5;   // [px]
constexpr double kTitleFont = 14.0;   // [px]
constexpr double kLegendFont = 11.5;  // [px]
constexpr std::string_view kTextColor = "#222222";
constexpr std::string_view kAxisColor = "#555555";
constexpr std::string_view kGridColor = "#e3e3e3";
constexpr std::string_view kMinorGridColor = "#f1f1f1";

constexpr std::array<std::string_view, 8> kPalette = {
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"};

// Fixed notation without trailing zeros; locale-independent, unlike printf.
std::string fixed(double v, int decimals, bool strip_zeros = true) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v,
                                 std::chars_format::fixed, decimals);
  if (ec != std::errc{}) return "0";
  std::string s(buf.data(), end);
  if (strip_zeros && s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);
  return s;
}

// Pixel coordinates: a tenth of a pixel is finer than any screen needs.
void append_coord(std::string& out, double v) {
  if (!std::isfinite(v)) v = 0.0;  // unreachable by construction; never write "nan"
  out += fixed(v, 1);
}

std::string coord(double v) {
  std::string s;
  append_coord(s, v);
  return s;
}

// Rough advance width of proportional sans-serif text, for layout only.
double text_width(std::string_view text, double font_size) {
  std::size_t code_points = 0;
  for (unsigned char c : text)
    if ((c & 0xC0u) != 0x80u) ++code_points;
  return static_cast<double>(code_points) * font_size * 0.56;
}

std::string minus_sign(std::string s) {
  if (!s.empty() && s.front() == '-') s.replace(0, 1, "\u2212");
  return s;
}

bool is_decade(double v) {
  const double k = std::round(std::log10(v));
  return std::abs(v / std::pow(10.0, k) - 1.0) < 1e-9;
}

struct TickLabel {
  std::string svg;  // escaped content of a <text> element
  double width = 0.0;
};

TickLabel linear_label(double v, double step) {
  const std::string s = format_tick(v, step);
  return {xml_escape(s), text_width(s, kTickFont)};
}

// The decimals a 1-2-5 label of a log axis needs: those of its own leading digit.
double plain_step(double v) { return std::pow(10.0, std::floor(std::log10(v) + 1e-9)); }

TickLabel log_label(double v) {
  if (is_decade(v)) {
    const int k = static_cast<int>(std::lround(std::log10(v)));
    const std::string exponent = minus_sign(std::to_string(k));
    return {"10<tspan dy=\"-0.45em\" font-size=\"0.75em\">" + exponent + "</tspan>",
            text_width("10", kTickFont) + 0.75 * text_width(exponent, kTickFont)};
  }
  return linear_label(v, plain_step(v));
}

struct Range {
  double lo = 0.0, hi = 0.0;
  bool any = false;
  void add(double v) {
    if (!any) {
      lo = hi = v;
      any = true;
    } else {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
};

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }

Range data_extent(const std::vector<Series>& series, bool of_x, const PlotOptions& o) {
  Range r;
  for (const Series& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      // A point counts only if it would be drawn, i.e. both coordinates are usable.
      if (!usable(s.x[i], o.x.log) || !usable(s.y[i], o.y.log)) continue;
      r.add(of_x ? s.x[i] : s.y[i]);
    }
  }
  return r;
}

struct AxisLayout {
  double lo = 0.0, hi = 1.0;
  Ticks ticks;
  std::vector<TickLabel> labels;
};

std::vector<TickLabel> labels_for(const Ticks& t, bool log) {
  std::vector<TickLabel> out;
  out.reserve(t.major.size());
  // A log axis under two decades labels 1, 2 and 5 (step 0): plain numbers read better there.
  for (double v : t.major)
    out.push_back(log && t.step > 0.0 ? log_label(v) : linear_label(v, log ? plain_step(v) : t.step));
  return out;
}

AxisLayout layout_linear(const Axis& a, const Range& data, int max_ticks) {
  double lo = a.min.value_or(data.any ? data.lo : (a.max ? *a.max - 1.0 : 0.0));
  double hi = a.max.value_or(data.any ? data.hi : (a.min ? *a.min + 1.0 : 1.0));
  const double scale = std::max(std::abs(lo), std::abs(hi));
  if (!(hi - lo > 1e-12 * scale)) {
    // All values equal (or the data lies beyond a fixed limit): open a range around them.
    const double pad = scale > 0.0 ? 0.1 * scale : 1.0;
    if (a.min) {
      hi = lo + 2.0 * pad;
    } else if (a.max) {
      lo = hi - 2.0 * pad;
    } else {
      lo -= pad;
      hi += pad;
    }
  } else {
    // The margin keeps extreme samples (a step settling at 1, a cost floor) off the frame.
    const double span = hi - lo;
    if (!a.min) lo -= a.margin * span;
    if (!a.max) hi += a.margin * span;
  }
  AxisLayout out;
  out.lo = lo;
  out.hi = hi;
  out.ticks = linear_ticks(lo, hi, max_ticks);
  out.labels = labels_for(out.ticks, false);
  return out;
}

AxisLayout layout_log(const Axis& a, const Range& data) {
  double llo = std::log10(a.min.value_or(data.any ? data.lo : (a.max ? *a.max / 10.0 : 1.0)));
  double lhi = std::log10(a.max.value_or(data.any ? data.hi : (a.min ? *a.min * 10.0 : 10.0)));
  if (!(lhi - llo > 1e-9)) {
    if (a.min) {
      lhi = llo + 1.0;
    } else if (a.max) {
      llo = lhi - 1.0;
    } else {
      llo -= 0.5;
      lhi += 0.5;
    }
  } else {
    const double span = lhi - llo;
    if (!a.min) llo -= a.margin * span;
    if (!a.max) lhi += a.margin * span;
  }
  AxisLayout out;
  out.lo = std::pow(10.0, llo);
  out.hi = std::pow(10.0, lhi);
  if (a.min) out.lo = *a.min;  // exactly as given, not through a round trip of log10
  if (a.max) out.hi = *a.max;
  out.ticks = log_ticks(out.lo, out.hi);
  out.labels = labels_for(out.ticks, true);
  return out;
}

AxisLayout layout_axis(const Axis& a, const Range& data, int max_ticks) {
  return a.log ? layout_log(a, data) : layout_linear(a, data, max_ticks);
}

// Widens `axis` symmetrically to `span`, keeping the ticks inside it.
void widen_to(AxisLayout& axis, double span, int max_ticks) {
  const double mid = 0.5 * (axis.lo + axis.hi);
  axis.lo = mid - 0.5 * span;
  axis.hi = mid + 0.5 * span;
  axis.ticks = linear_ticks(axis.lo, axis.hi, max_ticks);
  axis.labels = labels_for(axis.ticks, false);
}

struct Scale {
  double lo, hi;  // data
  double p0, p1;  // pixels of lo and hi
  bool log;
  [[nodiscard]] double operator()(double v) const {
    const double t = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                         : (v - lo) / (hi - lo);
    return p0 + t * (p1 - p0);
  }
};

struct Pt {
  double x, y;
};

struct Box {
  double left, top, right, bottom;
  [[nodiscard]] double width() const { return right - left; }
  [[nodiscard]] double height() const { return bottom - top; }
  [[nodiscard]] bool contains(Pt p) const {
    return p.x >= left - 1e-9 && p.x <= right + 1e-9 && p.y >= top - 1e-9 && p.y <= bottom + 1e-9;
  }
};

// Liang-Barsky: the part of segment p->q inside the box as parameters t0 <= t1 in [0, 1].
bool clip_segment(Pt p, Pt q, const Box& b, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const double dx = q.x - p.x, dy = q.y - p.y;
  const std::array<double, 4> ps = {-dx, dx, -dy, dy};
  const std::array<double, 4> qs = {p.x - b.left, b.right - p.x, p.y - b.top, b.bottom - p.y};
  for (int i = 0; i < 4; ++i) {
    if (ps[i] == 0.0) {
      if (qs[i] < 0.0) return false;
      continue;
    }
    const double r = qs[i] / ps[i];
    if (ps[i] < 0.0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
  }
  return true;
}

using Polyline = std::vector<Pt>;

// Splits the pixel points of one series at skipped samples, then clips each run to the box.
std::vector<Polyline> visible_polylines(const Series& s, const Scale& sx, const Scale& sy,
                                        const Box& box) {
  std::vector<Polyline> runs(1);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!usable(s.x[i], sx.log) || !usable(s.y[i], sy.log)) {
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    const Pt p{sx(s.x[i]), sy(s.y[i])};
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {  // overflow of extreme data
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    runs.back().push_back(p);
  }
  std::vector<Polyline> out;
  for (const Polyline& run : runs) {
    if (run.size() == 1) {
      if (box.contains(run[0])) out.push_back(run);
      continue;
    }
    Polyline cur;
    auto flush = [&] {
      if (!cur.empty()) out.push_back(std::move(cur));
      cur.clear();
    };
    for (std::size_t i = 1; i < run.size(); ++i) {
      const Pt p = run[i - 1], q = run[i];
      double t0 = 0.0, t1 = 1.0;
      if (!clip_segment(p, q, box, t0, t1)) {
        flush();
        continue;
      }
      const Pt a{p.x + t0 * (q.x - p.x), p.y + t0 * (q.y - p.y)};
      const Pt b{p.x + t1 * (q.x - p.x), p.y + t1 * (q.y - p.y)};
      if (t0 > 0.0) flush();  // entering the box: a new piece starts on its edge
      if (cur.empty()) cur.push_back(a);
      cur.push_back(b);
      if (t1 < 1.0) flush();  // leaving the box
    }
    flush();
  }
  return out;
}

Polyline decimate(const Polyline& line) {
  const bool grows = std::adjacent_find(line.begin(), line.end(), [](Pt a, Pt b) {
                       return b.x < a.x;
                     }) == line.end();
  Polyline out;
  if (grows) {
    std::vector<double> xs(line.size()), ys(line.size());
    for (std::size_t i = 0; i < line.size(); ++i) {
      xs[i] = line[i].x;
      ys[i] = line[i].y;
    }
    const auto buckets = static_cast<std::size_t>(std::ceil(xs.back() - xs.front())) + 1;
    for (std::size_t i : decimate_min_max(xs, ys, buckets)) out.push_back(line[i]);
    return out;
  }
  // A curve that turns back (an x-y path): keep points at least half a pixel apart.
  out.push_back(line.front());
  for (std::size_t i = 1; i + 1 < line.size(); ++i) {
    const Pt last = out.back();
    if (std::hypot(line[i].x - last.x, line[i].y - last.y) >= 0.5) out.push_back(line[i]);
  }
  out.push_back(line.back());
  return out;
}

std::string path_data(const std::vector<Polyline>& lines) {
  std::string d;
  for (const Polyline& line : lines) {
    long px = std::numeric_limits<long>::min(), py = px;
    std::size_t written = 0;
    for (const Pt& p : line) {
      // Skip points that round to the previous one: they add bytes, not ink.
      const long rx = std::lround(p.x * 10.0), ry = std::lround(p.y * 10.0);
      if (written > 0 && rx == px && ry == py) continue;
      d += written == 0 ? "M" : (written == 1 ? "L" : " ");
      append_coord(d, p.x);
      d += ',';
      append_coord(d, p.y);
      ++written;
      px = rx;
      py = ry;
    }
    // A lone point: a zero-length segment, which the round cap draws as a dot.
    if (written == 1) d += "h0";
  }
  return d;
}

std::string stroke_attrs(std::string_view color, double width, bool dashed) {
  std::string a = " fill=\"none\" stroke=\"" + xml_escape(color) + "\" stroke-width=\"" +
                  fixed(width, 2) + "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
  if (dashed) a += " stroke-dasharray=\"" + fixed(4.0 * width, 1) + " " + fixed(2.5 * width, 1) + "\"";
  return a;
}

std::string text_element(double x, double y, std::string_view anchor, double size,
                         std::string_view escaped, std::string_view extra = {}) {
  std::string s = "<text x=\"" + coord(x) + "\" y=\"" + coord(y) + "\" text-anchor=\"" +
                  std::string(anchor) + "\" font-size=\"" + fixed(size, 1) + "\"";
  if (!extra.empty()) s += " " + std::string(extra);
  s += ">";
  s += escaped;
  s += "</text>";
  return s;
}

double max_label_width(const AxisLayout& a) {
  double w = 0.0;
  for (const TickLabel& l : a.labels) w = std::max(w, l.width);
  return w;
}

struct LegendEntry {
  std::string label, color;
  double width;
  bool dashed, markers;
};

constexpr double kLegendRow = 18.0;
constexpr double kLegendSwatch = 24.0;

double legend_width(const std::vector<LegendEntry>& entries) {
  double w = 0.0;
  for (const LegendEntry& e : entries) w = std::max(w, text_width(e.label, kLegendFont));
  return 10.0 + kLegendSwatch + 6.0 + w + 10.0;
}

std::string render_legend(const std::vector<LegendEntry>& entries, double x, double y) {
  const double w = legend_width(entries);
  const double h = 8.0 + kLegendRow * static_cast<double>(entries.size());
  std::string s = "<g class=\"legend\">";
  s += "<rect x=\"" + coord(x) + "\" y=\"" + coord(y) + "\" width=\"" + coord(w) + "\" height=\"" +
       coord(h) + "\" rx=\"3\" fill=\"#ffffff\" fill-opacity=\"0.88\" stroke=\"#cccccc\"/>";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double cy = y + 4.0 + kLegendRow * (static_cast<double>(i) + 0.5);
    const double x0 = x + 10.0, x1 = x0 + kLegendSwatch;
    s += "<path d=\"M" + coord(x0) + "," + coord(cy) + "H" + coord(x1) + "\"" +
         stroke_attrs(e.color, e.width, e.dashed) + "/>";
    if (e.markers)
      s += "<circle cx=\"" + coord(0.5 * (x0 + x1)) + "\" cy=\"" + coord(cy) + "\" r=\"" +
           fixed(std::max(2.0, 1.6 * e.width), 1) + "\" fill=\"" + xml_escape(e.color) + "\"/>";
    s += text_element(x1 + 6.0, cy + 0.36 * kLegendFont, "start", kLegendFont, xml_escape(e.label),
                      "fill=\"" + std::string(kTextColor) + "\"");
  }
  s += "</g>";
  return s;
}

void throw_if_invalid(const PlotOptions& o, const std::vector<Series>& series) {
  if (auto err = o.validate()) throw std::invalid_argument(*err);
  for (const Series& s : series)
    if (auto err = s.validate()) throw std::invalid_argument(*err);
}

// The plot drawn in the rectangle (0, 0) - (width, height) of the caller's coordinates.
std::string render_body(const PlotOptions& o, const std::vector<Series>& series) {
  std::vector<LegendEntry> legend;
  std::vector<std::string> colors;
  std::size_t next_color = 0;
  for (const Series& s : series) {
    std::string c = s.color.empty() ? std::string(kPalette[next_color++ % kPalette.size()])
                                    : s.color;
    if (!s.label.empty()) legend.push_back({s.label, c, s.width, s.dashed, s.markers});
    colors.push_back(std::move(c));
  }
  const bool show_legend = o.legend && !legend.empty();
  const bool outside = show_legend && o.legend_position == LegendPosition::outside_right;

  AxisLayout ax = layout_axis(o.x, data_extent(series, true, o), o.max_ticks);
  AxisLayout ay = layout_axis(o.y, data_extent(series, false, o), o.max_ticks);

  const double W = o.width, H = o.height;
  const double top = o.title.empty() ? 14.0 : 38.0;
  const double bottom = H - (8.0 + kTickFont + 8.0 + (o.x.label.empty() ? 0.0 : kLabelFont + 10.0));
  double right = W - 16.0;
  if (outside) right = W - legend_width(legend) - 20.0;
  Box box{};
  // The left margin holds the y tick labels, which equal aspect can change: settle in two passes.
  for (int pass = 0; pass < 2; ++pass) {
    const double left = 8.0 + (o.y.label.empty() ? 0.0 : kLabelFont + 10.0) + max_label_width(ay) + 8.0;
    double r = right;
    if (!outside && !ax.labels.empty()) r = std::min(r, W - 4.0 - 0.5 * ax.labels.back().width);
    box = {left, top, std::max(left + 40.0, r), std::max(top + 40.0, bottom)};
    if (!o.equal_aspect || pass == 1) break;
    ay = layout_axis(o.y, data_extent(series, false, o), o.max_ticks);
    ax = layout_axis(o.x, data_extent(series, true, o), o.max_ticks);
    const double ux = (ax.hi - ax.lo) / box.width(), uy = (ay.hi - ay.lo) / box.height();
    // Widen the axis that has more pixels per unit, so both end up with the coarser scale.
    if (ux > uy) {
      widen_to(ay, ux * box.height(), o.max_ticks);
    } else {
      widen_to(ax, uy * box.width(), o.max_ticks);
    }
  }
  if (o.equal_aspect) {
    // The box may have moved by a pixel or two in the second pass: restore equal units exactly.
    const double ux = (ax.hi - ax.lo) / box.width(), uy = (ay.hi - ay.lo) / box.height();
    if (ux > uy) {
      widen_to(ay, ux * box.height(), o.max_ticks);
    } else {
      widen_to(ax, uy * box.width(), o.max_ticks);
    }
  }

  const Scale sx{ax.lo, ax.hi, box.left, box.right, o.x.log};
  const Scale sy{ay.lo, ay.hi, box.bottom, box.top, o.y.log};

  std::string s;
  s.reserve(16384);
  s += "<rect x=\"0\" y=\"0\" width=\"" + coord(W) + "\" height=\"" + coord(H) +
       "\" fill=\"#ffffff\"/>";
  if (!o.title.empty())
    s += text_element(0.5 * (box.left + box.right), 24.0, "middle", kTitleFont,
                      xml_escape(o.title), "font-weight=\"600\" fill=\"" + std::string(kTextColor) + "\"");

  // Grid: minor first so that majors draw over them.
  std::string minor_d, major_d, tick_d;
  for (double v : ax.ticks.minor) {
    const double px = sx(v);
    minor_d += "M" + coord(px) + "," + coord(box.top) + "V" + coord(box.bottom);
    tick_d += "M" + coord(px) + "," + coord(box.bottom) + "v2.5";
  }
  for (double v : ay.ticks.minor) {
    const double py = sy(v);
    minor_d += "M" + coord(box.left) + "," + coord(py) + "H" + coord(box.right);
    tick_d += "M" + coord(box.left) + "," + coord(py) + "h-2.5";
  }
  for (double v : ax.ticks.major) {
    const double px = sx(v);
    major_d += "M" + coord(px) + "," + coord(box.top) + "V" + coord(box.bottom);
    tick_d += "M" + coord(px) + "," + coord(box.bottom) + "v5";
  }
  for (double v : ay.ticks.major) {
    const double py = sy(v);
    major_d += "M" + coord(box.left) + "," + coord(py) + "H" + coord(box.right);
    tick_d += "M" + coord(box.left) + "," + coord(py) + "h-5";
  }
  if (!minor_d.empty())
    s += "<path d=\"" + minor_d + "\" stroke=\"" + std::string(kMinorGridColor) +
         "\" stroke-width=\"1\" fill=\"none\" shape-rendering=\"crispEdges\"/>";
  if (!major_d.empty())
    s += "<path d=\"" + major_d + "\" stroke=\"" + std::string(kGridColor) +
         "\" stroke-width=\"1\" fill=\"none\" shape-rendering=\"crispEdges\"/>";

  // Series.
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& ser = series[k];
    std::vector<Polyline> lines = visible_polylines(ser, sx, sy, box);
    if (ser.x.size() > o.decimate_above)
      for (Polyline& line : lines)
        if (line.size() > 4) line = decimate(line);
    std::string d = ser.line ? path_data(lines) : std::string();
    if (!d.empty()) {
      s += "<path class=\"series\" d=\"" + d + "\"" + stroke_attrs(colors[k], ser.width, ser.dashed);
      if (!ser.label.empty()) s += " data-label=\"" + xml_escape(ser.label) + "\"";
      s += "/>";
    }
    if (ser.markers) {
      std::string m = "<g fill=\"" + xml_escape(colors[k]) + "\">";
      const std::string r = fixed(std::max(2.0, 1.6 * ser.width), 1);
      bool any = false;
      // At the samples themselves (not where clipping cut the line), every n-th of a long series.
      const std::size_t every = ser.x.size() / o.decimate_above + 1;
      for (std::size_t i = 0; i < ser.x.size(); i += every) {
        if (!usable(ser.x[i], sx.log) || !usable(ser.y[i], sy.log)) continue;
        const Pt p{sx(ser.x[i]), sy(ser.y[i])};
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !box.contains(p)) continue;
        m += "<circle cx=\"" + coord(p.x) + "\" cy=\"" + coord(p.y) + "\" r=\"" + r + "\"/>";
        any = true;
      }
      m += "</g>";
      if (any) s += m;
    }
  }

  // Frame, ticks, labels.
  s += "<rect x=\"" + coord(box.left) + "\" y=\"" + coord(box.top) + "\" width=\"" +
       coord(box.width()) + "\" height=\"" + coord(box.height()) + "\" fill=\"none\" stroke=\"" +
       std::string(kAxisColor) + "\" stroke-width=\"1\" shape-rendering=\"crispEdges\"/>";
  if (!tick_d.empty())
    s += "<path d=\"" + tick_d + "\" stroke=\"" + std::string(kAxisColor) +
         "\" stroke-width=\"1\" fill=\"none\" shape-rendering=\"crispEdges\"/>";
  s += "<g fill=\"" + std::string(kTextColor) + "\">";
  for (std::size_t i = 0; i < ax.ticks.major.size(); ++i)
    s += text_element(sx(ax.ticks.major[i]), box.bottom + 8.0 + kTickFont, "middle", kTickFont,
                      ax.labels[i].svg);
  for (std::size_t i = 0; i < ay.ticks.major.size(); ++i)
    s += text_element(box.left - 8.0, sy(ay.ticks.major[i]) + 0.35 * kTickFont, "end", kTickFont,
                      ay.labels[i].svg);
  if (!o.x.label.empty())
    s += text_element(0.5 * (box.left + box.right), box.bottom + 8.0 + kTickFont + 8.0 + kLabelFont,
                      "middle", kLabelFont, xml_escape(o.x.label));
  if (!o.y.label.empty()) {
    const double lx = 8.0 + kLabelFont, ly = 0.5 * (box.top + box.bottom);
    s += "<text transform=\"translate(" + coord(lx) + "," + coord(ly) +
         ") rotate(-90)\" x=\"0\" y=\"0\" text-anchor=\"middle\" font-size=\"" + fixed(kLabelFont, 1) +
         "\">" + xml_escape(o.y.label) + "</text>";
  }
  s += "</g>";

  if (show_legend) {
    const double lw = legend_width(legend);
    const double lh = 8.0 + kLegendRow * static_cast<double>(legend.size());
    double lx = box.right - lw - 8.0, ly = box.top + 8.0;
    switch (o.legend_position) {
      case LegendPosition::top_right: break;
      case LegendPosition::top_left: lx = box.left + 8.0; break;
      case LegendPosition::bottom_right: ly = box.bottom - lh - 8.0; break;
      case LegendPosition::bottom_left:
        lx = box.left + 8.0;
        ly = box.bottom - lh - 8.0;
        break;
      case LegendPosition::outside_right: lx = box.right + 12.0; break;
    }
    s += render_legend(legend, lx, ly);
  }
  return s;
}

std::string svg_open(double width, double height, std::string_view title) {
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + coord(width) +
                  "\" height=\"" + coord(height) + "\" viewBox=\"0 0 " + coord(width) + " " +
                  coord(height) + "\" font-family=\"" + std::string(kFontFamily) +
                  "\" role=\"img\"";
  if (!title.empty()) s += " aria-label=\"" + xml_escape(title) + "\"";
  s += ">";
  if (!title.empty()) s += "<title>" + xml_escape(title) + "</title>";
  return s;
}

std::string axis_check(const char* name, const Axis& a) {
  const std::string p = std::string("plot.") + name;
  std::ostringstream os;
  if (a.min && !std::isfinite(*a.min)) {
    os << p << ".min = " << *a.min << ": must be finite";
  } else if (a.max && !std::isfinite(*a.max)) {
    os << p << ".max = " << *a.max << ": must be finite";
  } else if (a.min && a.max && !(*a.min < *a.max)) {
    os << p << ".min = " << *a.min << ", " << p << ".max = " << *a.max
       << ": min must be less than max";
  } else if (a.log && a.min && !(*a.min > 0.0)) {
    os << p << ".min = " << *a.min << ": must be > 0 on a log axis";
  } else if (a.log && a.max && !(*a.max > 0.0)) {
    os << p << ".max = " << *a.max << ": must be > 0 on a log axis";
  } else if (!(a.margin >= 0.0 && a.margin <= 1.0)) {
    os << p << ".margin = " << a.margin << ": must be between 0 and 1";
  }
  return os.str();
}

}  // namespace

std::span<const std::string_view> palette() { return kPalette; }

std::optional<std::string> Series::validate() const {
  std::ostringstream os;
  if (x.size() != y.size()) {
    os << "series '" << label << "': x has " << x.size() << " points, y has " << y.size();
    return os.str();
  }
  if (!std::isfinite(width) || !(width > 0.0)) {
    os << "series '" << label << "': width = " << width << ": must be finite and > 0";
    return os.str();
  }
  return std::nullopt;
}

std::optional<std::string> PlotOptions::validate() const {
  std::ostringstream os;
  if (width < 160 || width > 10000) {
    os << "plot.width = " << width << ": must be between 160 and 10000";
    return os.str();
  }
  if (height < 120 || height > 10000) {
    os << "plot.height = " << height << ": must be between 120 and 10000";
    return os.str();
  }
  if (max_ticks < 2 || max_ticks > 50) {
    os << "plot.max_ticks = " << max_ticks << ": must be between 2 and 50";
    return os.str();
  }
  if (decimate_above < 16) {
    os << "plot.decimate_above = " << decimate_above << ": must be at least 16";
    return os.str();
  }
  if (auto e = axis_check("x", x); !e.empty()) return e;
  if (auto e = axis_check("y", y); !e.empty()) return e;
  if (equal_aspect && (x.log || y.log))
    return std::string("plot.equal_aspect: needs two linear axes (plot.") + (x.log ? "x" : "y") +
           ".log is set)";
  return std::nullopt;
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default:
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += "\xEF\xBF\xBD";
        } else {
          out += ch;
        }
    }
  }
  return out;
}

double nice_step(double span, int max_ticks) {
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double raw = span / static_cast<double>(std::max(1, max_ticks - 1));
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  // The tolerance keeps 10 / 5 from becoming a step of 5 through rounding.
  for (double m : {1.0, 2.0, 5.0})
    if (f <= m * (1.0 + 1e-9)) return m * mag;
  return 10.0 * mag;
}

Ticks linear_ticks(double lo, double hi, int max_ticks) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return t;
  auto ticks_with = [&](double step) {
    return std::floor(hi / step + 1e-9) - std::ceil(lo / step - 1e-9) + 1.0;
  };
  t.step = nice_step(hi - lo, max_ticks);
  // nice_step assumes ticks at both ends; when they fall inside, the next finer step may fit.
  const double mag = std::pow(10.0, std::floor(std::log10(t.step) + 1e-9));
  const double f = t.step / mag;
  const double finer = f < 1.5 ? 0.5 * mag : (f < 3.5 ? 1.0 * mag : 2.0 * mag);
  if (ticks_with(finer) <= max_ticks) t.step = finer;
  const double k0 = std::ceil(lo / t.step - 1e-9), k1 = std::floor(hi / t.step + 1e-9);
  for (double k = k0; k <= k1; k += 1.0) {
    double v = k * t.step;
    if (std::abs(v) < 1e-12 * t.step) v = 0.0;
    t.major.push_back(v);
  }
  return t;
}

Ticks log_ticks(double lo, double hi) {
  Ticks t;
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi)) return t;
  const double llo = std::log10(lo), lhi = std::log10(hi);
  const int k0 = static_cast<int>(std::ceil(llo - 1e-9));
  const int k1 = static_cast<int>(std::floor(lhi + 1e-9));
  const int decades = k1 - k0 + 1;
  if (decades >= 2) {
    const int step = decades > 10 ? (decades + 7) / 8 : 1;
    t.step = step;
    for (int k = k0; k <= k1; ++k) {
      const double v = std::pow(10.0, k);
      // Multiples of the step, counted from 10^0, so that labels stay on round exponents.
      if (((k % step) + step) % step == 0) {
        t.major.push_back(v);
      } else {
        t.minor.push_back(v);
      }
    }
    if (step == 1 && lhi - llo <= 6.0 + 1e-9) {
      for (int k = k0 - 1; k <= k1; ++k)
        for (int m = 2; m <= 9; ++m) {
          const double v = m * std::pow(10.0, k);
          if (v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9)) t.minor.push_back(v);
        }
      std::sort(t.minor.begin(), t.minor.end());
    }
    return t;
  }
  // Less than two decades in view: label 1, 2 and 5 of each decade, or more leading digits
  // while that gives fewer than three labels; the other digits are minors.
  t.step = 0.0;
  const std::array<std::vector<int>, 3> label_sets = {
      std::vector<int>{1, 2, 5}, std::vector<int>{1, 2, 3, 5, 7},
      std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9}};
  for (const auto& labelled : label_sets) {
    t.major.clear();
    t.minor.clear();
    for (int k = static_cast<int>(std::floor(llo)) - 1; k <= static_cast<int>(std::ceil(lhi)); ++k)
      for (int m = 1; m <= 9; ++m) {
        const double v = m * std::pow(10.0, k);
        if (v < lo * (1.0 - 1e-9) || v > hi * (1.0 + 1e-9)) continue;
        const bool major = std::find(labelled.begin(), labelled.end(), m) != labelled.end();
        (major ? t.major : t.minor).push_back(v);
      }
    if (t.major.size() >= 3) break;
  }
  return t;
}

std::string format_tick(double value, double step) {
  if (!std::isfinite(value)) return "";
  if (!(step > 0.0) || !std::isfinite(step)) step = std::abs(value) > 0.0 ? std::abs(value) : 1.0;
  if (std::abs(value) < 1e-9 * step) value = 0.0;
  const int step_exp = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  if (value != 0.0 && (std::abs(value) >= 1e6 || step < 1e-4)) {
    int e = static_cast<int>(std::floor(std::log10(std::abs(value)) + 1e-12));
    double mantissa = value / std::pow(10.0, e);
    const int decimals = std::clamp(e - step_exp, 0, 6);
    std::string m = fixed(mantissa, decimals, false);
    const double unit = std::pow(10.0, decimals);
    if (std::abs(std::round(mantissa * unit) / unit) >= 10.0) {  // rounding carried a digit
      ++e;
      mantissa /= 10.0;
      m = fixed(mantissa, decimals, false);
    }
    return minus_sign(m + "e" + std::to_string(e));
  }
  return minus_sign(fixed(value, std::max(0, -step_exp), false));
}

std::vector<std::size_t> decimate_min_max(std::span<const double> x, std::span<const double> y,
                                          std::size_t buckets) {
  const std::size_t n = std::min(x.size(), y.size());
  std::vector<std::size_t> out;
  const double x0 = n ? x[0] : 0.0, x1 = n ? x[n - 1] : 0.0;
  if (buckets == 0 || n <= 4 * buckets || !(x1 > x0)) {
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = i;
    return out;
  }
  out.reserve(4 * buckets);
  const double per = static_cast<double>(buckets) / (x1 - x0);
  auto bucket_of = [&](std::size_t i) {
    const double b = std::floor((x[i] - x0) * per);
    return static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(buckets - 1)));
  };
  std::size_t first = 0, lo = 0, hi = 0, current = bucket_of(0);
  auto emit = [&](std::size_t last) {
    std::array<std::size_t, 4> idx = {first, lo, hi, last};
    std::sort(idx.begin(), idx.end());
    for (std::size_t i = 0; i < idx.size(); ++i)
      if (i == 0 || idx[i] != idx[i - 1]) out.push_back(idx[i]);
  };
  for (std::size_t i = 1; i < n; ++i) {
    const std::size_t b = bucket_of(i);
    if (b != current) {
      emit(i - 1);
      first = lo = hi = i;
      current = b;
      continue;
    }
    if (y[i] < y[lo]) lo = i;
    if (y[i] > y[hi]) hi = i;
  }
  emit(n - 1);
  return out;
}

std::string render_svg(const PlotOptions& options, const std::vector<Series>& series) {
  throw_if_invalid(options, series);
  std::string s = svg_open(options.width, options.height, options.title);
  s += render_body(options, series);
  s += "</svg>";
  return s;
}

std::string render_grid(const std::vector<Panel>& panels, int columns, std::string_view title) {
  if (columns < 1) throw std::invalid_argument("grid columns = " + std::to_string(columns) +
                                               ": must be at least 1");
  for (const Panel& p : panels) throw_if_invalid(p.options, p.series);
  const double title_h = title.empty() ? 0.0 : 34.0;
  std::string body;
  double y = title_h, total_w = 0.0;
  for (std::size_t row = 0; row * columns < panels.size(); ++row) {
    double x = 0.0, row_h = 0.0;
    for (std::size_t c = 0; c < static_cast<std::size_t>(columns); ++c) {
      const std::size_t i = row * columns + c;
      if (i >= panels.size()) break;
      const Panel& p = panels[i];
      body += "<g transform=\"translate(" + coord(x) + "," + coord(y) + ")\">";
      body += render_body(p.options, p.series);
      body += "</g>";
      x += p.options.width;
      row_h = std::max(row_h, static_cast<double>(p.options.height));
    }
    total_w = std::max(total_w, x);
    y += row_h;
  }
  if (total_w <= 0.0) total_w = 160.0;
  std::string s = svg_open(total_w, std::max(y, title_h + 1.0), title);
  s += "<rect x=\"0\" y=\"0\" width=\"" + coord(total_w) + "\" height=\"" + coord(y) +
       "\" fill=\"#ffffff\"/>";
  if (!title.empty())
    s += text_element(0.5 * total_w, 24.0, "middle", kTitleFont + 1.0, xml_escape(title),
                      "font-weight=\"600\" fill=\"" + std::string(kTextColor) + "\"");
  s += body;
  s += "</svg>";
  return s;
}

}  // namespace quadtune::report
