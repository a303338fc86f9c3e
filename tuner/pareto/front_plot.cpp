#include "tuner/pareto/front_plot.hpp"

#include <stdexcept>

#include "report/svg_plot.hpp"

namespace quadtune {

namespace {

report::Series point(const std::string& label, double x, double y, const char* color) {
  report::Series s;
  s.label = label;
  s.x = {x};
  s.y = {y};
  s.color = color;
  s.markers = true;
  s.line = false;
  s.width = 2.5;
  return s;
}

report::Panel panel(const FrontPlot& p, std::size_t i, std::size_t j, bool line, int w, int h) {
  report::Panel out;
  out.options.x.label = p.axes[i];
  out.options.y.label = p.axes[j];
  out.options.width = w;
  out.options.height = h;
  report::Series front;
  front.label = "front (" + std::to_string(p.front.size()) + " points)";
  front.markers = true;
  front.line = line;
  front.width = 1.2;
  for (const auto& f : p.front) {
    front.x.push_back(f[i]);
    front.y.push_back(f[j]);
  }
  out.series.push_back(std::move(front));
  if (p.base) out.series.push_back(point("base gains", (*p.base)[i], (*p.base)[j], "#000000"));
  if (p.knee && *p.knee < p.front.size())
    out.series.push_back(point("knee", p.front[*p.knee][i], p.front[*p.knee][j], "#D55E00"));
  if (p.single) out.series.push_back(point(p.single_label, (*p.single)[i], (*p.single)[j], "#009E73"));
  return out;
}

}  // namespace

std::string front_svg(const FrontPlot& p) {
  const std::size_t m = p.axes.size();
  if (m < 2) throw std::invalid_argument("front_svg: needs two or more objectives");
  auto check = [&](const std::vector<double>& v, const char* what) {
    if (v.size() != m)
      throw std::invalid_argument(std::string("front_svg: ") + what + " has " + std::to_string(v.size()) +
                                  " objectives, the axes " + std::to_string(m));
  };
  for (const auto& f : p.front) check(f, "a front point");
  if (p.base) check(*p.base, "the base point");
  if (p.single) check(*p.single, "the single-objective point");
  if (m == 2) {
    report::Panel one = panel(p, 0, 1, true, 820, 420);
    one.options.title = p.title;
    one.options.legend_position = report::LegendPosition::outside_right;  // never over a point
    return report::render_svg(one.options, one.series);
  }
  std::vector<report::Panel> panels;
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j) {
      panels.push_back(panel(p, i, j, false, 560, 320));
      panels.back().options.legend_position = report::LegendPosition::outside_right;
    }
  return report::render_grid(panels, panels.size() >= 3 ? 3 : static_cast<int>(panels.size()), p.title);
}

}  // namespace quadtune
