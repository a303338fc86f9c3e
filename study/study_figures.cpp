#include "study/study_figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "study/study_text.hpp"

namespace quadtune {
namespace {

using namespace study_text;

using report::Panel;
using report::Series;


Series make_series(std::string label, std::vector<double> x, std::vector<double> y,
                   std::string color) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  return s;
}

Panel make_panel(std::string title, std::string x_label, std::string y_label, int width,
                 int height) {
  Panel p;
  p.options.title = std::move(title);
  p.options.x.label = std::move(x_label);
  p.options.y.label = std::move(y_label);
  p.options.width = width;
  p.options.height = height;
  return p;
}

// A time axis fits the run exactly.
Panel time_panel(std::string title, std::string y_label, int width, int height) {
  Panel p = make_panel(std::move(title), "t [s]", std::move(y_label), width, height);
  p.options.x.margin = 0.0;
  // Min/max per pixel column keeps every peak; a few hundred columns need no more points.
  p.options.decimate_above = 1000;
  return p;
}

std::string grid(const std::vector<Panel>& panels, int columns, const std::string& title) {
  if (panels.empty()) return {};
  return report::render_grid(panels, std::min<int>(columns, static_cast<int>(panels.size())),
                             title);
}

template <class Get>
std::vector<double> component(const std::vector<Vec3>& v, Get get) {
  std::vector<double> out;
  out.reserve(v.size());
  for (const auto& e : v) out.push_back(get(e));
  return out;
}

}  // namespace

std::string controller_color(ControllerKind c) {
  const auto pal = report::palette();
  const auto i = static_cast<std::size_t>(
      std::find(kAllControllerKinds.begin(), kAllControllerKinds.end(), c) -
      kAllControllerKinds.begin());
  return std::string(pal[i % pal.size()]);
}

std::string controller_colour_key() {
  // Okabe & Ito's names for the first four palette colours.
  return "PC blue, WC vermillion, MC bluish green, SC reddish purple";
}

StudyFigure reference_figure(const StudyIndex& ix) {
  StudyFigure f{"references", {}, {}};
  std::vector<Panel> panels;
  for (TaskKind task : {TaskKind::P2P, TaskKind::Helix}) {
    const ReferenceCurve* c = ix.reference(task);
    if (!c || c->t.empty()) continue;
    Panel xy = make_panel(name(task) + ": x-y view", "x [m]", "y [m]", 420, 360);
    xy.options.equal_aspect = true;
    xy.options.legend = false;
    xy.series.push_back(make_series("", c->x, c->y, std::string(report::palette()[0])));
    Panel z = time_panel(name(task) + ": z over time", "z [m]", 480, 360);
    z.options.legend = false;
    z.series.push_back(make_series("", c->t, c->z, std::string(report::palette()[0])));
    panels.push_back(std::move(xy));
    panels.push_back(std::move(z));
  }
  f.svg = grid(panels, 2, "Reference trajectories (T: designed by minimum-jerk quintics)");
  f.caption = "Fig. 4 of the paper: the T references the controllers track, as an x-y view "
              "(equal scale on both axes) and the height z over time.";
  return f;
}

StudyFigure convergence_figure(const StudyIndex& ix) {
  StudyFigure f{"convergence", {}, {}};
  std::vector<Panel> panels;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks()) {
      Panel panel = make_panel(p + ", " + name(task), "evaluations", "best L / untuned L",
                               500, 300);
      panel.options.x.margin = 0.0;
      // Lines start at the top left and fall towards the bottom right: no corner is free.
      panel.options.legend_position = report::LegendPosition::outside_right;
      for (ControllerKind k : ix.controllers()) {
        const TuningRecord* t = ix.tuning(p, k, task);
        if (!t || t->history.empty() || !(t->base_cost > 0.0) || !std::isfinite(t->base_cost))
          continue;
        std::vector<double> x = {0.0}, y = {1.0};
        for (const auto& h : t->history) {
          x.push_back(static_cast<double>(h.evaluations));
          y.push_back(h.best / t->base_cost);
        }
        for (double v : y)
          if (std::isfinite(v) && v > 0.0) lo = std::min(lo, v), hi = std::max(hi, v);
        Series s = make_series(std::string(controller_kind_label(k)), std::move(x), std::move(y),
                               controller_color(k));
        s.markers = s.x.size() <= 40;
        panel.series.push_back(std::move(s));
      }
      if (!panel.series.empty()) panels.push_back(std::move(panel));
    }
  // Costs sit near the hover power (~40 W) and tuning moves them by a few percent, so the raw
  // cost on a log axis is a flat line; the ratio to the untuned cost shows the gain directly.
  // A log axis only when the ratios span more than a factor of 5 (e.g. diverged starts).
  const bool log = std::isfinite(lo) && hi / lo > 5.0;
  for (auto& p : panels) p.options.y.log = log;
  f.svg = grid(panels, 2, "Tuning convergence (cuckoo search)");
  f.caption = std::string("Fig. 5 of the paper: the best cost found so far over the number of "
                          "evaluations, divided by the cost of the untuned gains (evaluation 0), "
                          "so that 0.9 means 10 % below the untuned cost. ") +
              (log ? "The ratios span more than a factor of 5, so the y axis is logarithmic."
                   : "Linear y axis: the costs stay near the hover power (about 40 W), and a "
                     "logarithmic axis of the raw cost would show a flat line.");
  return f;
}

StudyFigure cost_over_time_figure(const StudyIndex& ix, const std::string& profile,
                                  TaskKind task) {
  StudyFigure f{"cost_" + profile + "_" + name(task), {}, {}};
  std::vector<Panel> panels;
  for (const auto& c : ix.cases()) {
    Panel panel = time_panel(c, "L(t)", 340, 250);
    panel.options.legend_position = report::LegendPosition::top_left;
    for (ControllerKind k : ix.controllers()) {
      const CaseRecord* rec = ix.find(profile, k, task, c);
      if (!rec || rec->series.t.size() < 2) continue;
      panel.series.push_back(make_series(std::string(controller_kind_label(k)), rec->series.t,
                                         rec->series.L, controller_color(k)));
    }
    if (!panel.series.empty()) panels.push_back(std::move(panel));
  }
  f.svg = grid(panels, 3, "Running cost index L(t), " + profile + " profile, " + name(task));
  f.caption = std::string(task == TaskKind::P2P ? "Fig. 6" : "Fig. 8") +
              " of the paper: the running index L(t) (eq. 54 with the integrals up to t, "
              "divided by Ts, so L(Ts) = L), one panel per case, one line per controller; " +
              profile + " profile, task " + name(task) + ".";
  return f;
}

StudyFigure glance_figure(const StudyIndex& ix, const std::string& profile, TaskKind task) {
  StudyFigure f{"glance_" + profile + "_" + name(task), {}, {}};
  report::PlotOptions o;
  o.title = "L_rms per case, " + profile + " profile, " + name(task);
  o.x.label = "case (numbered in the caption)";
  o.x.min = 0.5;
  o.x.max = static_cast<double>(ix.cases().size()) + 0.5;
  o.y.label = "L_rms [W]";
  o.y.log = true;
  o.width = 500;
  o.height = 340;
  // The perturbed and published-gain cases (right) cost most: the legend sits top left.
  o.legend_position = report::LegendPosition::top_left;
  std::vector<Series> series;
  for (ControllerKind k : ix.controllers()) {
    std::vector<double> x, y;
    bool any = false;
    for (std::size_t c = 0; c < ix.cases().size(); ++c) {
      const CaseRecord* rec = ix.find(profile, k, task, ix.cases()[c]);
      const bool shown = rec && !rec->summary.diverged && std::isfinite(rec->summary.L_rms) &&
                         rec->summary.L_rms > 0.0;
      x.push_back(static_cast<double>(c + 1));
      y.push_back(shown ? rec->summary.L_rms : std::numeric_limits<double>::quiet_NaN());
      any = any || shown;
    }
    if (!any) continue;
    Series s = make_series(std::string(controller_kind_label(k)), std::move(x), std::move(y),
                           controller_color(k));
    s.markers = true;
    series.push_back(std::move(s));
  }
  if (series.empty()) return f;
  f.svg = report::render_svg(o, series);
  std::string numbered;
  for (std::size_t c = 0; c < ix.cases().size(); ++c)
    numbered += (c ? ", " : "") + std::to_string(c + 1) + " = " + ix.cases()[c];
  f.caption = "The cost index L_rms of each controller in each case (" + numbered +
              "), task " + name(task) + ", " + profile +
              " profile; a missing point is a run that diverged. The tables below give the "
              "numbers.";
  return f;
}

StudyFigure tgp_error_figure(const StudyIndex& ix, const std::string& profile, TaskKind task) {
  StudyFigure f{"errors_" + profile + "_" + name(task), {}, {}};
  struct Channel {
    const char* name;
    const char* unit;
    bool attitude;
    int index;
  };
  const Channel channels[] = {{"e_x", "m", false, 0},     {"e_y", "m", false, 1},
                              {"e_z", "m", false, 2},     {"e_phi", "rad", true, 0},
                              {"e_theta", "rad", true, 1}, {"e_psi", "rad", true, 2}};
  std::vector<Panel> panels;
  for (const auto& ch : channels) {
    Panel panel = time_panel(ch.name, std::string(ch.name) + " [" + ch.unit + "]", 340, 250);
    for (ControllerKind k : ix.controllers()) {
      const CaseRecord* rec = ix.find(profile, k, task, "TG-P");
      if (!rec) continue;
      const auto& src = ch.attitude ? rec->series.e_att : rec->series.e_pos;
      if (src.size() != rec->series.t.size() || src.size() < 2) continue;
      panel.series.push_back(make_series(std::string(controller_kind_label(k)), rec->series.t,
                                         component(src, [&](const Vec3& e) { return e[ch.index]; }),
                                         controller_color(k)));
      panel.series.back().width = 1.0;
    }
    // One legend is enough (the colours are those of every figure); more would hide data.
    panel.options.legend = panels.empty();
    if (!panel.series.empty()) panels.push_back(std::move(panel));
  }
  f.svg = grid(panels, 3, "Tracking errors in TG-P, " + profile + " profile, " + name(task));
  f.caption = std::string(task == TaskKind::P2P ? "Fig. 7" : "Fig. 9") +
              " of the paper: position errors [m] and attitude errors [rad] in TG-P (tuned "
              "gains, designed trajectory, perturbed vehicle with noise), true state against "
              "the reference the controller received; " + profile + " profile, task " +
              name(task) + ". Colours: " + controller_colour_key() + ".";
  return f;
}

StudyFigure pc_current_figure(const StudyIndex& ix) {
  StudyFigure f{"currents", {}, {}};
  std::vector<Panel> panels;
  double spacing = 0.0;  // of the plotted samples [s]
  for (const auto& p : ix.profiles())
    for (TaskKind task : ix.tasks()) {
      const CaseRecord* rec = ix.find(p, ControllerKind::PC, task, "TG-P");
      if (!rec || rec->series.currents.size() != rec->series.t.size() ||
          rec->series.t.size() < 2)
        continue;
      Panel panel = time_panel(p + ", " + name(task), "current [A]", 500, 300);
      panel.options.legend_position = report::LegendPosition::outside_right;
      const char* const motor[] = {"i1", "i2", "i3", "i4"};
      for (int m = 0; m < 4; ++m) {
        std::vector<double> y;
        y.reserve(rec->series.currents.size());
        for (const auto& c : rec->series.currents) y.push_back(c[m]);
        panel.series.push_back(make_series(motor[m], rec->series.t,
                                           std::move(y), std::string(report::palette()[m])));
        panel.series.back().width = 1.0;
      }
      spacing = rec->series.t[1] - rec->series.t[0];
      const double limit = max_feasible_current(rec->scenario.vehicle);
      Series lim = make_series("i(w_max)", {rec->series.t.front(), rec->series.t.back()},
                               {limit, limit}, "#000000");
      lim.dashed = true;
      panel.series.push_back(std::move(lim));
      panels.push_back(std::move(panel));
    }
  f.svg = grid(panels, 2, "PC's motor currents in TG-P");
  f.caption = "Fig. 10 of the paper: the four motor currents i_k = (d w_k^2 + c_v w_k) / k_m of "
              "PC in TG-P, per profile and task; the dashed line is the current at the rotor "
              "speed limit, i(w_max), above which a command is infeasible." +
              (spacing > 0.0 ? " The lines show one sample every " +
                                   report::format_significant(spacing * 1e3, 3) +
                                   " ms; the peak currents of the tables and findings are taken "
                                   "over every sample of the run, so they can be higher."
                             : std::string());
  return f;
}

}  // namespace quadtune
