#pragma once
// The study's figures as inline SVG (report/svg_plot.hpp), after the paper's:
//   references       Fig. 4: the T references, x-y view (equal aspect) and z over time
//   convergence      Fig. 5: best cost so far over evaluations, per profile and task, one line
//                    per controller, normalised by the untuned cost (see the caption)
//   cost_<p>_<task>  Figs. 6 and 8: the running index L(t), one panel per case
//   errors_<p>_<task> Figs. 7 and 9: position and attitude errors in TG-P
//   currents         Fig. 10: PC's motor currents in TG-P with the limit i(w_max)
// Controllers keep one colour in every figure (palette order PC, WC, MC, SC). A figure with
// no data to show is left out.
#include <string>
#include <vector>

#include "study/study_index.hpp"

namespace quadtune {

struct StudyFigure {
  std::string stem;     ///< DIR/figures/<stem>.svg
  std::string svg;      ///< empty: nothing to show
  std::string caption;  ///< what is plotted, and how to read it
};

StudyFigure reference_figure(const StudyIndex& ix);
StudyFigure convergence_figure(const StudyIndex& ix);
StudyFigure cost_over_time_figure(const StudyIndex& ix, const std::string& profile, TaskKind task);
/// The report's first figure for a task: L_rms per controller (one line each) across the
/// cases in table order, log scale; a diverged run leaves its point out.
StudyFigure glance_figure(const StudyIndex& ix, const std::string& profile, TaskKind task);
StudyFigure tgp_error_figure(const StudyIndex& ix, const std::string& profile, TaskKind task);
StudyFigure pc_current_figure(const StudyIndex& ix);

/// The colour of a controller in every figure.
std::string controller_color(ControllerKind c);

/// "PC blue, WC vermillion, ...": the colours in words, for captions.
std::string controller_colour_key();

}  // namespace quadtune
