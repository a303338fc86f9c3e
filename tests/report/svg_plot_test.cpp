#include "report/svg_plot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "xml_wellformed.hpp"

namespace quadtune::report {
namespace {

using ::quadtune::testing::xml_problem;

struct Pt {
  double x, y;
};

// The subpaths of a path written by render_svg ("M x,yL x,y x,y..." and "M x,yh0").
std::vector<std::vector<Pt>> parse_path(const std::string& d) {
  std::vector<std::vector<Pt>> out;
  std::string token;
  auto flush = [&] {
    if (token.empty()) return;
    const std::size_t comma = token.find(',');
    out.back().push_back({std::stod(token.substr(0, comma)), std::stod(token.substr(comma + 1))});
    token.clear();
  };
  for (std::size_t i = 0; i < d.size(); ++i) {
    const char c = d[i];
    if (c == 'M') {
      flush();
      out.emplace_back();
    } else if (c == 'L' || c == ' ') {
      flush();
    } else if (c == 'h') {
      flush();
      while (i + 1 < d.size() && d[i + 1] != 'M') ++i;
    } else {
      token += c;
    }
  }
  flush();
  return out;
}

// Plain searching: std::regex recurses per character and overflows on long path data.
std::vector<std::vector<Pt>> series_paths(const std::string& svg) {
  std::vector<std::vector<Pt>> out;
  const std::string key = "class=\"series\" d=\"";
  for (std::size_t p = svg.find(key); p != std::string::npos; p = svg.find(key, p + 1)) {
    const std::size_t b = p + key.size();
    auto sub = parse_path(svg.substr(b, svg.find('"', b) - b));
    out.insert(out.end(), sub.begin(), sub.end());
  }
  return out;
}

struct Frame {
  double x, y, w, h;
};

Frame plot_frame(const std::string& svg) {
  const std::regex re(
      "<rect x=\"([^\"]+)\" y=\"([^\"]+)\" width=\"([^\"]+)\" height=\"([^\"]+)\" fill=\"none\"");
  std::smatch m;
  if (!std::regex_search(svg, m, re)) throw std::runtime_error("no plot frame in the SVG");
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
}

std::vector<Pt> circles(const std::string& svg) {
  std::vector<Pt> out;
  const std::regex re("<circle cx=\"([^\"]+)\" cy=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  return out;
}

// Designated initializers that skip members trip -Wmissing-field-initializers; build instead.
Series line(std::string label, std::vector<double> x = {}, std::vector<double> y = {}) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

Series with_markers(Series s) {
  s.markers = true;
  return s;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

PlotOptions fixed_box(double lo, double hi) {
  PlotOptions o;
  o.x.min = lo;
  o.x.max = hi;
  o.y.min = lo;
  o.y.max = hi;
  o.legend = false;
  return o;
}

TEST(XmlChecker, AcceptsWellFormedAndRejectsMalformedDocuments) {
  EXPECT_EQ(xml_problem("<?xml version=\"1.0\"?><a x=\"1\" y='2'><b/>t &amp; u &#x3C;</a>"), "");
  EXPECT_NE(xml_problem("<a><b></a>"), "");
  EXPECT_NE(xml_problem("<a x=1/>"), "");
  EXPECT_NE(xml_problem("<a>fish & chips</a>"), "");
  EXPECT_NE(xml_problem("<a>x < y</a>"), "");
  EXPECT_NE(xml_problem("<a x=\"<\"/>"), "");
  EXPECT_NE(xml_problem("<a/><b/>"), "");
  EXPECT_NE(xml_problem("<a x=\"1\" x=\"2\"/>"), "");
  EXPECT_NE(xml_problem("<a>"), "");
}

TEST(PlotOptions, DefaultsAreValid) {
  EXPECT_EQ(PlotOptions{}.validate(), std::nullopt);
  EXPECT_EQ(Series{}.validate(), std::nullopt);
}

TEST(PlotOptions, RejectionsNameTheFieldAndTheRule) {
  PlotOptions o;
  o.width = 50;
  EXPECT_EQ(o.validate(), "plot.width = 50: must be between 160 and 10000");
  o = {};
  o.y.log = true;
  o.y.min = 0.0;
  EXPECT_EQ(o.validate(), "plot.y.min = 0: must be > 0 on a log axis");
  o = {};
  o.x.min = 5.0;
  o.x.max = 1.0;
  EXPECT_EQ(o.validate(), "plot.x.min = 5, plot.x.max = 1: min must be less than max");
  o = {};
  o.equal_aspect = true;
  o.y.log = true;
  EXPECT_EQ(o.validate(), "plot.equal_aspect: needs two linear axes (plot.y.log is set)");
}

TEST(Series, MismatchedLengthsAreRejectedByRender) {
  const Series s = line("L(t)", {1, 2, 3}, {1, 2, 3, 4});
  EXPECT_EQ(s.validate(), "series 'L(t)': x has 3 points, y has 4");
  try {
    (void)render_svg(PlotOptions{}, {s});
    FAIL() << "render_svg accepted a malformed series";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "series 'L(t)': x has 3 points, y has 4");
  }
}

TEST(LinearTicks, ZeroToTenStepsByTwo) {
  const Ticks t = linear_ticks(0.0, 10.0, 7);
  EXPECT_DOUBLE_EQ(t.step, 2.0);
  EXPECT_EQ(t.major, (std::vector<double>{0, 2, 4, 6, 8, 10}));
}

TEST(LinearTicks, StepsAreOneTwoOrFiveTimesAPowerOfTen) {
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {0, 1}, {-3.7, 12.2}, {1e-5, 3e-5}, {100, 100000}, {-0.02, 0.013}, {0, 30}}) {
    const Ticks t = linear_ticks(lo, hi, 7);
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << lo << ".." << hi << " step " << t.step;
    EXPECT_GE(t.major.size(), 2u) << lo << ".." << hi;
    EXPECT_LE(t.major.size(), 7u) << lo << ".." << hi;
    for (double v : t.major) {
      EXPECT_GE(v, lo - 1e-9 * t.step);
      EXPECT_LE(v, hi + 1e-9 * t.step);
    }
  }
}

TEST(LogTicks, MilliToHundredGivesDecadesWithMinors) {
  const Ticks t = log_ticks(1e-3, 1e2);
  ASSERT_EQ(t.major.size(), 6u);
  const double expected[] = {1e-3, 1e-2, 1e-1, 1, 10, 100};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(t.major[i] / expected[i], 1.0, 1e-12);
  EXPECT_EQ(t.minor.size(), 5u * 8u);
  EXPECT_NEAR(t.minor.front(), 2e-3, 1e-15);
  EXPECT_NEAR(t.minor.back(), 90.0, 1e-12);
}

TEST(LogTicks, ManyDecadesLabelEveryFewOnly) {
  const Ticks t = log_ticks(1e-12, 1e6);
  EXPECT_LE(t.major.size(), 10u);
  EXPECT_GE(t.major.size(), 4u);
  EXPECT_GT(t.step, 1.0);
}

TEST(FormatTick, UsesDecimalsOfTheStepAndATrueMinus) {
  EXPECT_EQ(format_tick(0.5, 0.1), "0.5");
  EXPECT_EQ(format_tick(2.0, 0.5), "2.0");  // as many decimals as its neighbours
  EXPECT_EQ(format_tick(10.0, 2.0), "10");
  EXPECT_EQ(format_tick(9.96e6, 1e4), "9.96e6");
  EXPECT_EQ(format_tick(-0.0, 0.25), "0.0");
  EXPECT_EQ(format_tick(-2.0, 1.0), "\u22122");
  EXPECT_EQ(format_tick(-1e-17, 0.2), "0.0");
  EXPECT_EQ(format_tick(2.5e6, 5e5), "2.5e6");
  EXPECT_EQ(format_tick(3e-5, 1e-5), "3e-5");
}

std::vector<Series> demo_series() {
  Series a = line("PC <ref> & \"x\"");
  Series b = line("WC");
  b.width = 2.0;
  b.dashed = true;
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.1 * i;
    a.x.push_back(t);
    a.y.push_back(std::sin(t));
    b.x.push_back(t);
    b.y.push_back(0.5 * std::cos(t));
  }
  return {a, b};
}

TEST(RenderSvg, IsWellFormedXmlWithTheSvgNamespace) {
  PlotOptions o;
  o.title = "Tracking error";
  o.x.label = "t [s]";
  o.y.label = "e [m]";
  const std::string svg = render_svg(o, demo_series());
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_TRUE(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\"")) << svg.substr(0, 80);
  EXPECT_TRUE(svg.ends_with("</svg>"));
  EXPECT_NE(svg.find(">t [s]</text>"), std::string::npos);
  EXPECT_NE(svg.find("class=\"legend\""), std::string::npos);
}

TEST(RenderSvg, EscapesEveryText) {
  PlotOptions o;
  o.title = "a<b & \"c\" > 'd'";
  o.x.label = "x<1";
  o.y.label = "y&z";
  const std::string svg = render_svg(o, demo_series());
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("a&lt;b &amp; &quot;c&quot; &gt; &#39;d&#39;"), std::string::npos);
  EXPECT_NE(svg.find("PC &lt;ref&gt; &amp; &quot;x&quot;"), std::string::npos);
  EXPECT_NE(svg.find("x&lt;1"), std::string::npos);
  EXPECT_NE(svg.find("y&amp;z"), std::string::npos);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  EXPECT_EQ(svg.find("<ref>"), std::string::npos);
}

TEST(RenderSvg, PointsMapInsideThePlotBoxAtTheirPlace) {
  const Series s = with_markers(line("", {0, 5, 10}, {0, 5, 10}));
  const std::string svg = render_svg(fixed_box(0, 10), {s});
  const Frame f = plot_frame(svg);
  const std::vector<Pt> c = circles(svg);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0].x, f.x, 0.06);
  EXPECT_NEAR(c[0].y, f.y + f.h, 0.06);
  EXPECT_NEAR(c[1].x, f.x + 0.5 * f.w, 0.06);
  EXPECT_NEAR(c[1].y, f.y + 0.5 * f.h, 0.06);
  EXPECT_NEAR(c[2].x, f.x + f.w, 0.06);
  EXPECT_NEAR(c[2].y, f.y, 0.06);
  EXPECT_GT(f.w, 400.0);  // the margins leave most of the 640 px to the data
  EXPECT_GT(f.h, 280.0);
}

TEST(RenderSvg, ClipsSeriesToThePlotBox) {
  const Series s = line("", {-5, 2, 20, 8, 3, 30}, {-5, 3, 30, 8, 3, -40});
  const std::string svg = render_svg(fixed_box(0, 10), {s});
  const Frame f = plot_frame(svg);
  const auto paths = series_paths(svg);
  ASSERT_FALSE(paths.empty());
  std::size_t points = 0;
  for (const auto& p : paths)
    for (const Pt& q : p) {
      ++points;
      EXPECT_GE(q.x, f.x - 0.06);
      EXPECT_LE(q.x, f.x + f.w + 0.06);
      EXPECT_GE(q.y, f.y - 0.06);
      EXPECT_LE(q.y, f.y + f.h + 0.06);
    }
  EXPECT_GE(points, 6u);     // the visible parts are there, cut at the edges
  EXPECT_EQ(paths.size(), 2u);  // leaving the box at (20, 30) breaks the line
}

TEST(RenderSvg, MarkersSitOnVisibleSamplesOnly) {
  const Series s = with_markers(line("", {2, 20, 8}, {2, 20, 8}));
  const std::string svg = render_svg(fixed_box(0, 10), {s});
  const Frame f = plot_frame(svg);
  const auto c = circles(svg);
  ASSERT_EQ(c.size(), 2u);  // (20, 20) lies outside; the line's exit point is no sample
  EXPECT_NEAR(c[0].x, f.x + 0.2 * f.w, 0.06);
  EXPECT_NEAR(c[1].x, f.x + 0.8 * f.w, 0.06);
}

TEST(RenderSvg, NonFinitePointsBreakTheLineAndNeverReachTheOutput) {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  const Series s = line("e", {0, 1, 2, 3, 4, 5, nan, 7}, {0, 1, nan, 3, inf, 5, 6, 7});
  const std::string svg = render_svg(PlotOptions{}, {s});
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(lower(svg).find("nan"), std::string::npos);
  EXPECT_EQ(lower(svg).find("inf"), std::string::npos);
  const auto paths = series_paths(svg);
  // Runs: {0,1} {3} {5} {7}.
  ASSERT_EQ(paths.size(), 4u);
  EXPECT_EQ(paths[0].size(), 2u);
  EXPECT_EQ(paths[1].size(), 1u);
}

TEST(RenderSvg, LogAxisDropsNonPositiveValues) {
  PlotOptions o;
  o.y.log = true;
  o.y.margin = 0.0;
  const Series s = line("", {0, 1, 2, 3, 4, 5}, {1, 0, -1, 10, 100, 1000});
  const std::string svg = render_svg(o, {s});
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(lower(svg).find("nan"), std::string::npos);
  const auto paths = series_paths(svg);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0].size(), 1u);
  EXPECT_EQ(paths[1].size(), 3u);
  // Decade labels as 10 with a raised exponent.
  EXPECT_NE(svg.find("10<tspan dy=\"-0.45em\" font-size=\"0.75em\">3</tspan>"), std::string::npos);
  const Frame f = plot_frame(svg);
  EXPECT_NEAR(paths[1][2].y, f.y, 0.06);  // 1000 is the top decade
}

TEST(RenderSvg, EmptyAndConstantSeriesGiveFiniteCoordinates) {
  const std::vector<std::vector<Series>> cases = {
      {},
      {line("empty")},
      {line("flat", {0, 1, 2}, {3, 3, 3})},
      {line("one", {2}, {2})},
      {line("zero", {0, 0}, {0, 0})},
  };
  for (bool log : {false, true}) {
    for (const auto& c : cases) {
      PlotOptions o;
      o.x.log = log;
      o.y.log = log;
      const std::string svg = render_svg(o, c);
      EXPECT_EQ(xml_problem(svg), "");
      EXPECT_EQ(lower(svg).find("nan"), std::string::npos) << svg;
      EXPECT_EQ(lower(svg).find("inf"), std::string::npos) << svg;
      EXPECT_GE(count(svg, "</text>"), 4u) << "axes need tick labels even without data";
    }
  }
  // A flat line sits inside the box, not on its edge.
  const std::string svg = render_svg(PlotOptions{}, cases[2]);
  const Frame f = plot_frame(svg);
  const auto paths = series_paths(svg);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_GT(paths[0][0].y, f.y + 1.0);
  EXPECT_LT(paths[0][0].y, f.y + f.h - 1.0);
}

TEST(RenderSvg, MarginKeepsExtremesOffTheFrameUnlessZero) {
  const Series s = line("", {0, 1, 2, 3}, {0, 0.5, 1, 1});
  for (bool log : {false, true}) {
    PlotOptions o;
    o.y.log = log;
    const Series data = log ? line("", {0, 1, 2, 3}, {1, 10, 100, 100}) : s;
    const std::string svg = render_svg(o, {data});
    const Frame f = plot_frame(svg);
    const auto paths = series_paths(svg);
    ASSERT_EQ(paths.size(), 1u);
    EXPECT_NEAR(paths[0].front().y, f.y + f.h - f.h * 0.04 / 1.08, 0.1) << "log " << log;
    EXPECT_NEAR(paths[0].back().y, f.y + f.h * 0.04 / 1.08, 0.1) << "log " << log;
    o.y.margin = 0.0;
    o.x.margin = 0.0;
    const std::string tight = render_svg(o, {data});
    const Frame g = plot_frame(tight);
    const auto p = series_paths(tight);
    EXPECT_NEAR(p[0].front().x, g.x, 0.06);
    EXPECT_NEAR(p[0].front().y, g.y + g.h, 0.06);
    EXPECT_NEAR(p[0].back().y, g.y, 0.06);
  }
  PlotOptions bad;
  bad.x.margin = -0.5;
  EXPECT_EQ(bad.validate(), "plot.x.margin = -0.5: must be between 0 and 1");
}

TEST(DecimateMinMax, KeepsExtremesAndEndsOfEveryColumn) {
  const std::size_t n = 30000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 0.001 * static_cast<double>(i);
    y[i] = std::sin(0.01 * static_cast<double>(i)) + 0.2 * std::sin(1.3 * static_cast<double>(i));
  }
  y[12345] = 100.0;
  y[20001] = -50.0;
  const auto kept = decimate_min_max(x, y, 500);
  EXPECT_LE(kept.size(), 4u * 500u);
  EXPECT_GT(kept.size(), 500u);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  auto has = [&](std::size_t i) { return std::find(kept.begin(), kept.end(), i) != kept.end(); };
  EXPECT_TRUE(has(0));
  EXPECT_TRUE(has(n - 1));
  EXPECT_TRUE(has(12345));
  EXPECT_TRUE(has(20001));
  // Short input is left alone.
  EXPECT_EQ(decimate_min_max(std::vector<double>{0, 1, 2}, std::vector<double>{1, 2, 3}, 10).size(), 3u);
}

TEST(RenderSvg, LongSeriesGiveASmallSvgWithTheSameExtremes) {
  Series s = line("i_1 [A]");
  for (int i = 0; i < 30000; ++i) {
    s.x.push_back(0.001 * i);
    s.y.push_back(std::sin(0.002 * i) + 0.3 * std::sin(1.7 * i));
  }
  s.y[7777] = 4.0;
  s.y[22222] = -3.0;
  PlotOptions o;
  const std::string small = render_svg(o, {s});
  o.decimate_above = 1000000;
  const std::string full = render_svg(o, {s});
  EXPECT_EQ(xml_problem(small), "");
  EXPECT_LT(small.size(), 60000u);
  EXPECT_GT(full.size(), 3 * small.size());
  auto y_range = [](const std::string& svg) {
    double lo = 1e9, hi = -1e9;
    for (const auto& p : series_paths(svg))
      for (const Pt& q : p) {
        lo = std::min(lo, q.y);
        hi = std::max(hi, q.y);
      }
    return std::pair{lo, hi};
  };
  EXPECT_EQ(y_range(small), y_range(full));
}

TEST(RenderSvg, LongXyPathIsThinnedButKeepsItsEnds) {
  Series s = line("path");
  for (int i = 0; i <= 30000; ++i) {
    const double t = 2.0 * std::numbers::pi * i / 30000.0;
    s.x.push_back(std::cos(t));
    s.y.push_back(std::sin(2.0 * t));
  }
  const std::string svg = render_svg(PlotOptions{}, {s});
  EXPECT_LT(svg.size(), 60000u);
  const auto paths = series_paths(svg);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_GT(paths[0].size(), 200u);  // still a smooth figure eight
}

TEST(RenderSvg, EqualAspectGivesOneUnitTheSameLengthOnBothAxes) {
  PlotOptions o;
  o.equal_aspect = true;
  o.legend = false;
  const Series s = with_markers(line("", {0, 10, 0}, {0, 0, 2}));
  const std::string svg = render_svg(o, {s});
  const auto c = circles(svg);
  ASSERT_EQ(c.size(), 3u);
  const double px_per_x = (c[1].x - c[0].x) / 10.0;
  const double px_per_y = (c[0].y - c[2].y) / 2.0;
  EXPECT_NEAR(px_per_x, px_per_y, 0.05 * px_per_x);
}

TEST(RenderSvg, SeriesWithoutColourTakeThePaletteInOrder) {
  auto series = demo_series();
  series.push_back(line("own", {0, 1}, {0, 1}));
  series.back().color = "#123456";
  const std::string svg = render_svg(PlotOptions{}, series);
  EXPECT_NE(svg.find("stroke=\"" + std::string(palette()[0]) + "\""), std::string::npos);
  EXPECT_NE(svg.find("stroke=\"" + std::string(palette()[1]) + "\""), std::string::npos);
  EXPECT_NE(svg.find("stroke=\"#123456\""), std::string::npos);
  EXPECT_EQ(svg.find("stroke=\"" + std::string(palette()[2]) + "\""), std::string::npos);
}

TEST(RenderGrid, PlacesEveryPanelInOneWellFormedSvg) {
  std::vector<Panel> panels(3);
  for (auto& p : panels) {
    p.options.width = 400;
    p.options.height = 300;
    p.series = {demo_series()[0]};
  }
  const std::string svg = render_grid(panels, 2, "Motor currents");
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("width=\"800\" height=\"634\""), std::string::npos) << svg.substr(0, 200);
  EXPECT_EQ(count(svg, "class=\"series\""), 3u);
  EXPECT_EQ(count(svg, "<svg"), 1u);
  EXPECT_NE(svg.find("translate(0,334)"), std::string::npos);
}

// Not a check of looks, but it leaves figures under /tmp for a person to open.
TEST(RenderSvg, WritesExampleFiguresForViewing) {
  const auto dir = std::filesystem::temp_directory_path() / "quadtune_report_examples";
  std::filesystem::create_directories(dir);

  PlotOptions conv;
  conv.title = "Tuning convergence";
  conv.x.label = "generation";
  conv.y.label = "best cost L";
  conv.y.log = true;
  std::vector<Series> cs;
  for (int k = 0; k < 3; ++k) {
    Series s = line(std::string("run ") + char('A' + k));
    s.markers = k == 0;
    for (int g = 0; g <= 60; ++g) {
      s.x.push_back(g);
      s.y.push_back(50.0 + 2e4 * std::exp(-0.12 * (k + 1) * g) * (1.0 + 0.2 * std::sin(g)));
    }
    cs.push_back(s);
  }
  const std::string svg1 = render_svg(conv, cs);

  PlotOptions xy;
  xy.title = "Trajectory (x\u2013y view)";
  xy.x.label = "x [m]";
  xy.y.label = "y [m]";
  xy.equal_aspect = true;
  xy.legend_position = LegendPosition::outside_right;
  Series ref = line("reference"), pc = line("PC"), wc = line("WC");
  ref.color = "#000000";
  ref.width = 1.2;
  ref.dashed = true;
  for (int i = 0; i <= 30000; ++i) {
    const double t = 2.0 * std::numbers::pi * i / 30000.0;
    ref.x.push_back(std::cos(t));
    ref.y.push_back(0.5 * std::sin(2 * t));
    pc.x.push_back(1.03 * std::cos(t) + 0.01 * std::sin(40 * t));
    pc.y.push_back(0.5 * std::sin(2 * t) * 0.97);
    wc.x.push_back(0.95 * std::cos(t + 0.05));
    wc.y.push_back(0.5 * std::sin(2 * t + 0.1));
  }
  const std::string svg2 = render_svg(xy, {ref, pc, wc});

  std::vector<Panel> panels;
  for (int m = 0; m < 4; ++m) {
    Panel p;
    p.options.title = "Motor " + std::to_string(m + 1);
    p.options.width = 420;
    p.options.height = 260;
    p.options.x.label = "t [s]";
    p.options.y.label = "i [A]";
    p.options.legend = false;
    Series s = line("i");
    for (int i = 0; i < 30000; ++i) {
      s.x.push_back(0.001 * i);
      s.y.push_back(1.2 + 0.1 * m + 0.3 * std::exp(-0.001 * i) * std::sin(0.05 * i) +
                    0.05 * std::sin(1.9 * i));
    }
    p.series = {s};
    panels.push_back(p);
  }
  const std::string svg3 = render_grid(panels, 2, "Motor currents");

  for (const auto& [name, text] : {std::pair{"convergence.svg", svg1}, std::pair{"trajectory.svg", svg2},
                                   std::pair{"currents.svg", svg3}}) {
    EXPECT_EQ(xml_problem(text), "") << name;
    std::ofstream(dir / name) << text;
    EXPECT_TRUE(std::filesystem::exists(dir / name));
  }
}

}  // namespace
}  // namespace quadtune::report
